/// @file
/// Reference trajectories (see trajectory.hpp).
#include "hosmo/core/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace hosmo {

namespace {

double quintic_s(double x, int d) {
  x = std::clamp(x, 0.0, 1.0);
  switch (d) {
    case 0:
      return x * x * x * (10 + x * (-15 + 6 * x));
    case 1:
      return x * x * (30 + x * (-60 + 30 * x));
    default:
      return x * (60 + x * (-180 + 120 * x));
  }
}

}  // namespace

void evaluate_reference(const TrajectorySpec& tr, int n, double t, Eigen::VectorXd& q,
                        Eigen::VectorXd& dq, Eigen::VectorXd& ddq) {
  q.setZero(n);
  dq.setZero(n);
  ddq.setZero(n);
  switch (tr.kind) {
    case TrajectorySpec::Kind::fourier: {
      const double w = 2.0 * M_PI * tr.base_frequency;
      q = tr.q0;
      for (int l = 1; l <= tr.a.cols(); ++l) {
        const double wl = w * l, s = std::sin(wl * t), c = std::cos(wl * t);
        for (int i = 0; i < n; ++i) {
          const double a = tr.a(i, l - 1), b = tr.b(i, l - 1);
          q(i) += a / wl * s - b / wl * c;
          dq(i) += a * c + b * s;
          ddq(i) += -a * wl * s + b * wl * c;
        }
      }
      break;
    }
    case TrajectorySpec::Kind::quintic: {
      const auto& T = tr.times;
      if (t >= T.back()) {
        q = tr.waypoints.back();
        break;
      }
      std::size_t s = 0;
      while (s + 2 < T.size() && t >= T[s + 1]) ++s;
      const double d = T[s + 1] - T[s], x = (t - T[s]) / d;
      const Eigen::VectorXd delta = tr.waypoints[s + 1] - tr.waypoints[s];
      q = tr.waypoints[s] + delta * quintic_s(x, 0);
      dq = delta * (quintic_s(x, 1) / d);
      ddq = delta * (quintic_s(x, 2) / (d * d));
      break;
    }
    case TrajectorySpec::Kind::csv: {
      // Stored as samples: times in tr.times, positions in tr.waypoints;
      // velocities/accelerations by central differences, linear interpolation.
      const auto& T = tr.times;
      const auto m = T.size();
      auto at = [&](std::size_t k) -> const Eigen::VectorXd& { return tr.waypoints[k]; };
      auto vel = [&](std::size_t k) -> Eigen::VectorXd {
        const std::size_t a = k ? k - 1 : 0, b = std::min(k + 1, m - 1);
        return (at(b) - at(a)) / (T[b] - T[a]);
      };
      auto acc = [&](std::size_t k) -> Eigen::VectorXd {
        if (m < 3) return Eigen::VectorXd::Zero(n);
        const std::size_t c = std::clamp<std::size_t>(k, 1, m - 2);
        const double h1 = T[c] - T[c - 1], h2 = T[c + 1] - T[c];
        return 2.0 * ((at(c + 1) - at(c)) / h2 - (at(c) - at(c - 1)) / h1) / (h1 + h2);
      };
      if (t <= T.front()) {
        q = at(0);
        break;
      }
      if (t >= T.back()) {
        q = at(m - 1);
        break;
      }
      const std::size_t k =
          static_cast<std::size_t>(std::upper_bound(T.begin(), T.end(), t) - T.begin()) - 1;
      const double x = (t - T[k]) / (T[k + 1] - T[k]);
      q = (1 - x) * at(k) + x * at(k + 1);
      dq = (1 - x) * vel(k) + x * vel(k + 1);
      ddq = (1 - x) * acc(k) + x * acc(k + 1);
      break;
    }
  }
}

}  // namespace hosmo
