/// @file
/// Super-Twisting unknown-input observer, eqs. (9) and (13), per joint:
///   x̂1' = x̂2 + λ √|e1| sign(e1),   x̂2' = f̂(τ, q, x̂2) + α sign(e1),
/// e1 = q − x̂1, f̂ = B(q)⁻¹ (τ − n̂(q, x̂2)) evaluated at the measured
/// positions and estimated velocities.  The injection z2 tends to
/// B⁻¹(Δτ − η) (eq. 15), from which the fault is estimated (eq. 20).
/// Fixed-size, allocation-free, noexcept step returning a status.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "hosmo/core/linalg.hpp"
#include "hosmo/core/model_interface.hpp"
#include "hosmo/core/planar_arm.hpp"
#include "hosmo/core/step_terms.hpp"

namespace hosmo {

/// What a runtime step reports; the step never throws.
enum class ObserverStatus {
  ok,                ///< state updated
  non_finite_input,  ///< q or τ had NaN/inf: the state was left unchanged
  diverged,          ///< the state became non-finite or |e1| exceeded the bound: reset needed
};

/// How the super-twisting law is discretised (docs/observers.md).
enum class Discretization {
  explicit_euler,  ///< sign terms at the old state: chatters at ±α·h²
  implicit,        ///< backward Euler with the set-valued sign (Brogliato, Acary, Mojallizadeh):
                   ///< the injection becomes the discrete equivalent control, no chattering
};

template <RuntimeModel M>
class SuperTwistingObserverFor {
 public:
  static constexpr int N = M::kJoints;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Model = M;

  SuperTwistingObserverFor() = default;
  /// Preconditions (validate once, before the loop): λ, α > 0, h > 0.
  SuperTwistingObserverFor(const Model& model, const Vec& lambda, const Vec& alpha, double h,
                           Discretization d = Discretization::implicit,
                           double divergence_bound = 1.0) noexcept
      : model_(model), lambda_(lambda), alpha_(alpha), h_(h), d_(d), bound_(divergence_bound) {}

  /// Starts at the measured position with the given velocity estimate.
  void reset(const Vec& q, const Vec& dq = Vec::Zero()) noexcept {
    x1_ = q;
    x2_ = dq;
    z2_.setZero();
    e1_.setZero();
  }

  /// One sample: q_k measured, τ_k commanded.  Updates x̂1, x̂2 and the
  /// injection z2 (rad/s²).  Also leaves B(q_k) for the fault estimate.
  ObserverStatus step(const Vec& q, const Vec& tau) noexcept {
    if (!all_finite(q) || !all_finite(tau)) return ObserverStatus::non_finite_input;
    Vec nb;
    model_.inertia_and_bias(q, x2_, B_, nb);
    return advance(q, cholesky_solve<N>(B_, tau - nb));  // f̂(τ, q, x̂2), held over the step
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
      const double lam = lambda_(i), al = alpha_(i);
      const double x1 = x1_(i), x2 = x2_(i);
      e1_(i) = q(i) - x1;
      if (d_ == Discretization::explicit_euler) {
        const double e = e1_(i), s = (e > 0) - (e < 0);
        const double z1 = lam * std::sqrt(std::abs(e)) * s;
        z2_(i) = al * s;
        x1_(i) = x1 + h * (x2 + z1);
        x2_(i) = x2 + h * (u(i) + z2_(i));
      } else {
        // Closed-form implicit step (reference/algorithms.md §1.3).
        const double b = q(i) - x1 - h * x2 - h2 * u(i);
        double x2n = 0.0;
        if (std::abs(b) <= h2 * al) {
          x2n = x2 + h * u(i) + b / h;
          x1_(i) = q(i);
        } else if (b > 0) {
          const double r = 0.5 * (-h * lam + std::sqrt(h2 * lam * lam + 4.0 * (b - h2 * al)));
          x2n = x2 + h * u(i) + h * al;
          x1_(i) = x1 + h * (x2n + lam * r);
        } else {
          const double r = 0.5 * (-h * lam + std::sqrt(h2 * lam * lam - 4.0 * (b + h2 * al)));
          x2n = x2 + h * u(i) - h * al;
          x1_(i) = x1 + h * (x2n - lam * r);
        }
        z2_(i) = (x2n - x2) / h - u(i);  // in [−α, α]; b/h² while sliding
        x2_(i) = x2n;
      }
    }
    if (!all_finite(x1_) || !all_finite(x2_) || e1_.cwiseAbs().maxCoeff() > bound_)
      return ObserverStatus::diverged;
    return ObserverStatus::ok;
  }

 public:
  [[nodiscard]] const Vec& injection() const noexcept { return z2_; }  ///< z2 (rad/s²)
  [[nodiscard]] const Vec& position_error() const noexcept {
    return e1_;
  }  ///< e1 = q − x̂1 before the step
  [[nodiscard]] const Vec& position_estimate() const noexcept { return x1_; }
  [[nodiscard]] const Vec& velocity_estimate() const noexcept { return x2_; }
  [[nodiscard]] const Mat& inertia() const noexcept { return B_; }  ///< B(q) of the last step

 private:
  Model model_{};
  Vec lambda_ = Vec::Ones(), alpha_ = Vec::Ones();
  double h_ = 1e-3;
  Discretization d_ = Discretization::implicit;
  double bound_ = 1.0;
  Vec x1_ = Vec::Zero(), x2_ = Vec::Zero(), z2_ = Vec::Zero(), e1_ = Vec::Zero();
  Mat B_ = Mat::Identity();
};

/// The planar arm's instantiation (the case study and every n = 2..6 planar arm).
template <int N>
using SuperTwistingObserver = SuperTwistingObserverFor<PlanarArm<double, N>>;

}  // namespace hosmo
