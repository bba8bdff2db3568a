/// @file
/// Generalised-momentum residual (De Luca and Mattone), the industrial
/// baseline: r = K [p − ∫(τ + Cᵀq̇ − g − F q̇ + r) ds − p(0)], p = B(q) q̇,
/// so ṙ = K(Δτ − r): each joint sees its own fault through k_i/(s + k_i).
/// Discretised with the r feedback implicit, r_k = (I + KΔt)⁻¹ K (p_k − I_k − p_0),
/// stable for every K > 0.  Velocities come from a backward difference of
/// the measured positions.  Its residual is already a torque: Δτ̂ = r.
#pragma once

#include <Eigen/Core>

#include "hosmo/core/linalg.hpp"
#include "hosmo/core/model_interface.hpp"
#include "hosmo/core/planar_arm.hpp"
#include "hosmo/core/step_terms.hpp"
#include "hosmo/core/super_twisting.hpp"

namespace hosmo {

template <RuntimeModel M>
class MomentumObserverFor {
 public:
  static constexpr int N = M::kJoints;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Model = M;

  MomentumObserverFor() = default;
  /// Preconditions: K > 0 (1/s), h > 0.
  MomentumObserverFor(const Model& model, const Vec& gain, double h) noexcept
      : model_(model), k_(gain), h_(h) {
    for (int i = 0; i < N; ++i) k_implicit_(i) = k_(i) / (1.0 + k_(i) * h_);
  }

  void reset(const Vec& q, const Vec& dq = Vec::Zero()) noexcept {
    q_prev_ = q;
    dq_ = dq;
    B_ = model_.inertia(q);
    p0_ = B_ * dq;
    integral_.setZero();
    r_.setZero();
  }

  ObserverStatus step(const Vec& q, const Vec& tau) noexcept {
    if (!all_finite(q) || !all_finite(tau)) return ObserverStatus::non_finite_input;
    dq_ = (q - q_prev_) / h_;
    q_prev_ = q;
    // ṗ = τ + Δτ + Cᵀq̇ − g − friction, and n = C q̇ + g + friction, so the
    // known part of ṗ is τ − n + (C + Cᵀ) q̇ = τ − n + Ḃ q̇.
    Vec n, p, beta;
    if constexpr (MomentumTermsModel<M, Vec>) {
      Vec Bdot_dq;
      model_.momentum_terms(q, dq_, n, p, Bdot_dq);  // n, B q̇, Ḃ q̇ without forming B or Ḃ
      beta = tau - n + Bdot_dq;
    } else {
      Mat Bdot;
      model_.inertia_bias_and_rate(q, dq_, B_, n, Bdot);
      beta = tau - n + Bdot * dq_;
      p = B_ * dq_;
    }
    return advance(p, beta);
  }

  /// The terms of a step at q: n, B q̇ and Ḃ q̇ at the backward-difference
  /// velocity from the last step's q (step_terms.hpp).
  void make_terms(const Vec& q,
                  MomentumTerms<N>& t) const noexcept requires MomentumTermsModel<M, Vec> {
    t.q = q;
    t.q_prev = q_prev_;
    const Vec dq = (q - q_prev_) / h_;
    model_.momentum_terms(q, dq, t.n, t.p, t.bdot_dq);
  }

  /// step(q, τ) with the terms given (precondition: t from make_terms at q,
  /// after the same previous step): the same numbers, bit for bit.
  ObserverStatus step(const Vec& q, const Vec& tau,
                      const MomentumTerms<N>& t) noexcept requires MomentumTermsModel<M, Vec> {
    if (!all_finite(q) || !all_finite(tau)) return ObserverStatus::non_finite_input;
    dq_ = (q - q_prev_) / h_;
    q_prev_ = q;
    const Vec beta = tau - t.n + t.bdot_dq;
    return advance(t.p, beta);
  }

  /// The q of the last step (or reset): make_terms' backward difference.
  [[nodiscard]] const Vec& previous_q() const noexcept { return q_prev_; }

 private:
  ObserverStatus advance(const Vec& p, const Vec& beta) noexcept {
    // I_k = I_{k−1} + h(β_k + r_k), r_k = K(p_k − I_k − p_0), solved for r_k.
    const Vec pre = integral_ + h_ * beta;
    r_ = k_implicit_.cwiseProduct(p - pre - p0_);  // K/(1 + K h) (p − I_{k−1} − hβ − p0)
    integral_ = pre + h_ * r_;
    return all_finite(r_) ? ObserverStatus::ok : ObserverStatus::diverged;
  }

 public:
  [[nodiscard]] const Vec& residual() const noexcept { return r_; }  ///< r ≈ Δτ (N·m)
  [[nodiscard]] const Vec& velocity_estimate() const noexcept { return dq_; }
  /// B(q) of the last step; for a model with momentum_terms (the spatial
  /// chain), which needs no B, B(q) at the last reset.
  [[nodiscard]] const Mat& inertia() const noexcept { return B_; }

 private:
  Model model_{};
  Vec k_ = Vec::Ones(), k_implicit_ = Vec::Constant(1.0 / 1.001);  ///< K/(1 + K h)
  double h_ = 1e-3;
  Vec q_prev_ = Vec::Zero(), dq_ = Vec::Zero(), p0_ = Vec::Zero(), integral_ = Vec::Zero(),
      r_ = Vec::Zero();
  Mat B_ = Mat::Identity();
};

/// The planar arm's instantiation (the case study and every n = 2..6 planar arm).
template <int N>
using MomentumObserver = MomentumObserverFor<PlanarArm<double, N>>;

}  // namespace hosmo
