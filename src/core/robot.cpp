/// @file
/// Positive-definiteness check of B(q) over the configuration space.
#include "hosmo/core/robot.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "hosmo/core/models.hpp"

namespace hosmo {

double min_inertia_eigenvalue(const RobotDescription& robot, const Eigen::VectorXd& theta) {
  return with_model(robot, theta, robot.extras, [&](const auto& arm) {
    constexpr int N = std::decay_t<decltype(arm)>::kJoints;
    // B depends on q2..qn only.  Deterministic sample: a coarse grid plus
    // quasi-random points (additive recurrence with irrational steps).
    double lo = std::numeric_limits<double>::infinity();
    Eigen::Matrix<double, N, 1> q = Eigen::Matrix<double, N, 1>::Zero();
    auto check = [&] {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(arm.inertia(q),
                                                                    Eigen::EigenvaluesOnly);
      lo = std::min(lo, es.eigenvalues()(0));
    };
    for (int corner = 0; corner < (1 << (N - 1)); ++corner) {
      for (int j = 1; j < N; ++j) q(j) = ((corner >> (j - 1)) & 1) ? M_PI : 0.0;
      check();
    }
    for (int s = 1; s <= 512; ++s) {
      for (int j = 1; j < N; ++j) q(j) = configuration_sample(s, j);
      check();
    }
    return lo;
  });
}

}  // namespace hosmo
