/// @file
/// Sub-Optimal unknown-input observer, eq. (17), as Bartolini, Ferrara and
/// Usai's algorithm, per joint:
///   x̂1' = x̂2 (z1 = 0),   x̂2' = f̂(τ, q, x̂2) + z2,
///   ż2 = α(t) W_MAX sign(s'' − ½ s''_MAX),   s'' = e2 + β e1,
/// with α(t) = α* while s'' lies between ½ s''_MAX and s''_MAX, else 1, and
/// s''_MAX the last extremum of s'' (a sign change of its increment).  The
/// velocity error e2 is not measured: it is the derivative of e1, taken by
/// an implicit super-twisting (robust exact) differentiator of e1.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "hosmo/core/linalg.hpp"
#include "hosmo/core/model_interface.hpp"
#include "hosmo/core/planar_arm.hpp"
#include "hosmo/core/super_twisting.hpp"

namespace hosmo {

template <RuntimeModel M>
class SubOptimalObserverFor {
 public:
  static constexpr int N = M::kJoints;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Model = M;

  SubOptimalObserverFor() = default;
  /// Preconditions: W_MAX·α' (`gain`) > 0, 0 < α* ≤ 1, β > 0, differentiator
  /// bound L > 0 (on |ë1|), h > 0.
  SubOptimalObserverFor(const Model& model, const Vec& gain, const Vec& alpha_star, const Vec& beta,
                        const Vec& differentiator_bound, double h,
                        double divergence_bound = 1.0) noexcept
      : model_(model),
        gain_(gain),
        astar_(alpha_star),
        beta_(beta),
        dl1_(1.5 * differentiator_bound.cwiseSqrt()),
        dl2_(1.1 * differentiator_bound),
        h_(h),
        bound_(divergence_bound) {}

  void reset(const Vec& q, const Vec& dq = Vec::Zero()) noexcept {
    x1_ = q;
    x2_ = dq;
    z2_.setZero();
    e1_.setZero();
    d0_.setZero();
    d1_.setZero();
    s_prev_.setZero();
    ds_prev_.setZero();
    s_max_.setZero();
    started_ = false;
  }

  ObserverStatus step(const Vec& q, const Vec& tau) noexcept {
    if (!all_finite(q) || !all_finite(tau)) return ObserverStatus::non_finite_input;
    Vec nb;
    model_.inertia_and_bias(q, x2_, B_, nb);
    return advance(q, cholesky_solve<N>(B_, tau - nb));
  }

  /// The terms of a step at q that do not depend on the state (step_terms.hpp).
  void make_terms(const Vec& q, InertiaTerms<N>& t) const noexcept requires(N >= 4) {
    make_inertia_terms(model_, q, t);
  }

  /// step(q, τ) with B(q) and its factor given (precondition: t.q is q):
  /// the same numbers, bit for bit.
  ObserverStatus step(const Vec& q, const Vec& tau, const InertiaTerms<N>& t) noexcept
      requires(N >= 4) {
    if (!all_finite(q) || !all_finite(tau)) return ObserverStatus::non_finite_input;
    B_ = t.B;
    return advance(q, t.factor.solve(tau - bias_from_terms(model_, q, x2_, t)));
  }

 private:
  ObserverStatus advance(const Vec& q, const Vec& u) noexcept {
    const double h = h_, h2 = h * h;
    for (int i = 0; i < N; ++i) {
      e1_(i) = q(i) - x1_(i);
      // Implicit super-twisting differentiator of e1 (no model input): d0 → e1, d1 → ė1 = e2.
      const double f = e1_(i), b = f - d0_(i) - h * d1_(i);
      double v = 0.0;
      if (std::abs(b) <= h2 * dl2_(i)) {
        d1_(i) += b / h;
        d0_(i) = f;
        v = d1_(i);
      } else if (b > 0) {
        const double r =
            0.5 * (-h * dl1_(i) + std::sqrt(h2 * dl1_(i) * dl1_(i) + 4.0 * (b - h2 * dl2_(i))));
        d1_(i) += h * dl2_(i);
        v = d1_(i) + dl1_(i) * r;
        d0_(i) += h * v;
      } else {
        const double r =
            0.5 * (-h * dl1_(i) + std::sqrt(h2 * dl1_(i) * dl1_(i) - 4.0 * (b + h2 * dl2_(i))));
        d1_(i) -= h * dl2_(i);
        v = d1_(i) - dl1_(i) * r;
        d0_(i) += h * v;
      }
      const double e2 = d1_(i);
      const double s = e2 + beta_(i) * e1_(i);  // s''
      if (started_) {
        const double ds = s - s_prev_(i);
        if (ds * ds_prev_(i) < 0) s_max_(i) = s_prev_(i);  // extremum at the previous sample
        if (ds != 0) ds_prev_(i) = ds;
      } else {
        s_max_(i) = s;
      }
      s_prev_(i) = s;
      const double arg = s - 0.5 * s_max_(i);
      const double alpha = (arg * (s_max_(i) - s) > 0) ? astar_(i) : 1.0;
      z2_(i) += h * alpha * gain_(i) * ((arg > 0) - (arg < 0));  // eq. (17)
      x1_(i) += h * x2_(i);
      x2_(i) += h * (u(i) + z2_(i));
    }
    started_ = true;
    if (!all_finite(x1_) || !all_finite(x2_) || !all_finite(z2_) ||
        e1_.cwiseAbs().maxCoeff() > bound_)
      return ObserverStatus::diverged;
    return ObserverStatus::ok;
  }

 public:
  [[nodiscard]] const Vec& injection() const noexcept { return z2_; }
  [[nodiscard]] const Vec& position_error() const noexcept { return e1_; }
  [[nodiscard]] const Vec& position_estimate() const noexcept { return x1_; }
  [[nodiscard]] const Vec& velocity_estimate() const noexcept { return x2_; }
  [[nodiscard]] const Mat& inertia() const noexcept { return B_; }

 private:
  Model model_{};
  Vec gain_ = Vec::Ones(), astar_ = Vec::Constant(0.6), beta_ = Vec::Ones();
  Vec dl1_ = Vec::Ones(), dl2_ = Vec::Ones();
  double h_ = 1e-3, bound_ = 1.0;
  Vec x1_ = Vec::Zero(), x2_ = Vec::Zero(), z2_ = Vec::Zero(), e1_ = Vec::Zero();
  Vec d0_ = Vec::Zero(), d1_ = Vec::Zero();
  Vec s_prev_ = Vec::Zero(), ds_prev_ = Vec::Zero(), s_max_ = Vec::Zero();
  bool started_ = false;
  Mat B_ = Mat::Identity();
};

/// The planar arm's instantiation (the case study and every n = 2..6 planar arm).
template <int N>
using SubOptimalObserver = SubOptimalObserverFor<PlanarArm<double, N>>;

}  // namespace hosmo
