/// @file
/// The model terms of one observer step that depend on the measured
/// positions alone, computed once and reused: the tuner replays every log
/// of its tuning set once per candidate, and these terms are the same for
/// every candidate.  A step given its terms gives the same numbers, bit for
/// bit, as the step that computes them (tests/test_spatial_runtime.cpp).
/// Trivially copyable; nothing here allocates.
#pragma once

#include <Eigen/Core>
#include <cstring>
#include <vector>

#include "hosmo/core/linalg.hpp"

namespace hosmo {

/// Super-Twisting and Sub-Optimal (N ≥ 4): B(q) and its LDLᵀ factor.
template <int N>
struct InertiaTerms {
  Eigen::Matrix<double, N, 1> q;  ///< the step's q (the terms hold for it alone)
  Eigen::Matrix<double, N, N> B;
  InertiaFactor<N> factor;
  /// cos q_i, sin q_i, for a model whose bias takes them (bias_with_trig).
  Eigen::Matrix<double, N, 1> cos_q, sin_q;
};

/// A model whose bias n(q, q̇) can reuse kept cos q and sin q.
template <class M, class Vec>
concept TrigBias = requires(const M& m, const Vec& a, Vec& b) {
  m.joint_trig(a, b, b);
  m.bias_with_trig(a, a, a, a, b);
};

/// A model with the momentum observer's one-pass terms (the spatial chain).
template <class M, class Vec>
concept MomentumTermsModel = requires(const M& m, const Vec& a, Vec& b) {
  m.momentum_terms(a, a, b, b, b);
};

/// InertiaTerms at q from `model` (the Super-Twisting and Sub-Optimal
/// observers' make_terms).
template <class M, int N>
void make_inertia_terms(const M& model, const Eigen::Matrix<double, N, 1>& q,
                        InertiaTerms<N>& t) noexcept {
  t.q = q;
  t.B = model.inertia(q);
  t.factor.factor(t.B);
  if constexpr (TrigBias<M, Eigen::Matrix<double, N, 1>>) model.joint_trig(q, t.cos_q, t.sin_q);
}

/// n(q, v) with the kept terms' cos and sin where the model takes them:
/// model.bias(q, v), bit for bit.
template <class M, int N>
[[nodiscard]] Eigen::Matrix<double, N, 1> bias_from_terms(const M& model,
                                                          const Eigen::Matrix<double, N, 1>& q,
                                                          const Eigen::Matrix<double, N, 1>& v,
                                                          const InertiaTerms<N>& t) noexcept {
  Eigen::Matrix<double, N, 1> n;
  if constexpr (TrigBias<M, Eigen::Matrix<double, N, 1>>)
    model.bias_with_trig(q, t.cos_q, t.sin_q, v, n);
  else
    n = model.bias(q, v);
  return n;
}

/// The momentum observer on a model with momentum_terms: n, B q̇ and Ḃ q̇ at
/// the step's q and backward-difference velocity (q − q_prev)/h, both from
/// the log.
template <int N>
struct MomentumTerms {
  Eigen::Matrix<double, N, 1> q, q_prev, n, p, bdot_dq;
};

/// One entry per observer step of a replay (bridged steps included), in
/// step order.  Sized by the caller before the replay; the steps only
/// write or read entries in place.
template <int N>
struct StepTermsStore {
  std::vector<InertiaTerms<N>> inertia;    ///< Super-Twisting and Sub-Optimal
  std::vector<MomentumTerms<N>> momentum;  ///< momentum
};

/// True when `terms_q` is the same q, bit for bit.
template <int N>
[[nodiscard]] inline bool same_q(const Eigen::Matrix<double, N, 1>& terms_q,
                                 const Eigen::Matrix<double, N, 1>& q) noexcept {
  return std::memcmp(terms_q.data(), q.data(), sizeof(double) * N) == 0;
}

}  // namespace hosmo
