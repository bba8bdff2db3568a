/// @file
/// The deployable runtime: an observer (Super-Twisting, Sub-Optimal or
/// momentum) with fault estimation (eq. 20) and alarms (eq. 19), built once
/// from a validated plain config and stepped at the control rate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <string>

#include "hosmo/core/decision.hpp"

#include "hosmo/core/momentum.hpp"
#include "hosmo/core/residual.hpp"
#include "hosmo/core/robot.hpp"
#include "hosmo/core/sub_optimal.hpp"
#include "hosmo/core/super_twisting.hpp"

namespace hosmo {

enum class ObserverKind { super_twisting, sub_optimal, momentum };
const char* observer_kind_name(ObserverKind k) noexcept;
const char* decision_kind_name(DecisionKind k) noexcept;
/// κ = h/bias_time of the CUSUM's bias estimate (0 for bias_time 0).
inline double cusum_bias_gain(double bias_time, double h) noexcept {
  return bias_time > 0 ? std::min(1.0, h / bias_time) : 0.0;
}

/// How Δτ̂ becomes alarms beyond the fixed thresholds (decision.hpp; an
/// `observer.yaml`'s `observer.decision` section).
struct DecisionConfig {
  DecisionKind kind = DecisionKind::threshold;
  // adaptive and motion
  Eigen::VectorXd t0;  ///< T0_i (N·m)
  // adaptive
  Eigen::VectorXd c;               ///< c_i, dimensionless
  Eigen::VectorXd noise_variance;  ///< σ²_i (N²m²)
  Eigen::MatrixXd covariance;      ///< Cov θ̂, P × P in the order of the robot's parameters
  // motion
  Eigen::VectorXd kv;  ///< N·m per rad/s of |q̇_i|
  Eigen::VectorXd ka;  ///< N·m per rad/s² of ‖q̈‖
  // cusum (normalised by the config's thresholds T_i)
  Eigen::VectorXd drift;  ///< ν_i per sample
  Eigen::VectorXd limit;  ///< h_i, > 0
  double bias_time = 0;   ///< s, time constant of the bias estimate b_i (0: none)
  /// Time constant (s) of the first-order low-pass on the velocity estimate
  /// and its difference quotient (the acceleration estimate) that feed the
  /// adaptive and motion thresholds.
  double state_filter = 0.01;
};

/// Everything the runtime needs (an `observer.yaml` in memory).  Run-time
/// sized; `Diagnoser<N>` copies it into fixed-size state.
struct ObserverConfig {
  RobotDescription robot;  ///< with the identified θ as `parameters`
  ObserverKind kind = ObserverKind::super_twisting;
  double sample_time = 0.001;  ///< s
  Discretization discretization = Discretization::implicit;
  // super_twisting, eq. (13)
  Eigen::VectorXd lambda;  ///< √-term gain per joint
  Eigen::VectorXd alpha;   ///< sign-term gain per joint (rad/s²)
  // sub_optimal, eq. (17)
  Eigen::VectorXd gain;                  ///< α'·W_MAX per joint (rad/s³)
  Eigen::VectorXd alpha_star;            ///< α* in (0, 1]
  Eigen::VectorXd beta;                  ///< β > 0 of s'' = e2 + β e1 (1/s)
  Eigen::VectorXd differentiator_bound;  ///< bound on |ë1| for the e2 differentiator (rad/s²)
  // momentum
  Eigen::VectorXd momentum_gain;  ///< K per joint (1/s)
  // fault estimation and residual evaluation
  Eigen::VectorXd p;              ///< eq. (16) time constant per joint (s), 0 = off
  int filter_stages = 1;          ///< eq. (16) stages in cascade (1: the paper's; 2: second order)
  Eigen::VectorXd a;              ///< eq. (18) coefficient per joint, 0 ≤ a < 0.2
  Eigen::VectorXd threshold;      ///< T_i (N·m)
  int debounce = 1;               ///< consecutive samples over T_i to raise the alarm
  int hold = 0;                   ///< samples the alarm stays up after
  double divergence_bound = 1.0;  ///< |e1| (rad) beyond which the step reports `diverged`
  DecisionConfig decision;        ///< threshold (the paper's eq. 19), adaptive, motion or cusum

  /// Checks every field; false with `error` naming the field and the rule.
  /// `field`, when given, receives the dotted name of the field that broke a rule.
  bool is_valid(std::string* error, std::string* field = nullptr) const;
};

/// The runtime for any model of the shared interface (model_interface.hpp).
template <RuntimeModel M>
class DiagnoserFor {
 public:
  static constexpr int N = M::kJoints;
  using Model = M;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Alarms = Eigen::Matrix<bool, N, 1>;

  /// Precondition: config.is_valid() and config.robot.joints == N.  The
  /// model is built from the config's robot by ModelFactory<M>.
  explicit DiagnoserFor(const ObserverConfig& c)
      : DiagnoserFor(c, ModelFactory<M>::make(c.robot)) {}

  /// The same with a model built by the caller.
  DiagnoserFor(const ObserverConfig& c, const M& model)
      : kind_(c.kind),
        decision_(c.decision.kind),
        h_(c.sample_time),
        fe_(settings(c), c.sample_time),
        vf_(Vec::Constant(c.decision.state_filter), c.sample_time),
        af_(Vec::Constant(c.decision.state_filter), c.sample_time) {
    setup_decision(c, model);
    switch (kind_) {
      case ObserverKind::super_twisting:
        st_ = SuperTwistingObserverFor<M>(model, c.lambda, c.alpha, c.sample_time, c.discretization,
                                          c.divergence_bound);
        break;
      case ObserverKind::sub_optimal:
        so_ = SubOptimalObserverFor<M>(model, c.gain, c.alpha_star, c.beta, c.differentiator_bound,
                                       c.sample_time, c.divergence_bound);
        break;
      case ObserverKind::momentum:
        mo_ = MomentumObserverFor<M>(model, c.momentum_gain, c.sample_time);
        break;
    }
  }

  void reset(const Vec& q, const Vec& dq = Vec::Zero()) noexcept {
    st_.reset(q, dq);
    so_.reset(q, dq);
    mo_.reset(q, dq);
    fe_.reset();
    v_prev_ = dq;
    vf_.reset(dq);
    af_.reset();
    scale_.setZero();
  }

  /// Whether this model keeps step terms (step_terms.hpp): the spatial
  /// chain's, whose B(q) and momentum terms dominate its step.
  static constexpr bool kKeepsTerms = N >= 4 && MomentumTermsModel<M, Vec>;

  /// Replays of one log (the tuner): the steps read their state-independent
  /// model terms from `store` (one entry per step, in order) instead of
  /// computing them, or with `fill` compute them and write them there
  /// first.  The numbers are the same, bit for bit; an entry whose q is
  /// not the step's is not used.  nullptr: compute every step (the
  /// default).  The store must outlive the steps; nothing is allocated.
  void use_terms(StepTermsStore<N>* store, bool fill) noexcept {
    terms_ = store;
    fill_ = fill;
    cursor_ = 0;
  }

  /// One control period: measured q, commanded τ.  Allocation-free.
  ObserverStatus step(const Vec& q, const Vec& tau) noexcept {
    ObserverStatus s = ObserverStatus::ok;
    switch (kind_) {
      case ObserverKind::super_twisting:
        s = st_step(q, tau);
        if (s != ObserverStatus::non_finite_input)
          fe_.step(st_.inertia(), st_.injection(), thresholds(q, st_.velocity_estimate()));
        break;
      case ObserverKind::sub_optimal:
        s = so_step(q, tau);
        if (s != ObserverStatus::non_finite_input)
          fe_.step(so_.inertia(), so_.injection(), thresholds(q, so_.velocity_estimate()));
        break;
      case ObserverKind::momentum:
        s = mo_step(q, tau);
        if (s != ObserverStatus::non_finite_input)
          fe_.step_torque(mo_.residual(), thresholds(q, mo_.velocity_estimate()));
        break;
    }
    return s;
  }

  /// Lost samples (a jittered-stamp robot, JointLog::steps): `periods`
  /// controller periods passed since the previous sample (q_prev, τ_prev).
  /// Steps the periods − 1 missing ones, q and τ interpolated linearly
  /// towards this sample (q, τ), resetting on a diverged step; then call
  /// step(q, τ).  periods ≤ 1 does nothing.  Allocation-free.  The one
  /// bridge of replay, replay_estimates and stream `observe`.
  void bridge(const Vec& q_prev, const Vec& tau_prev, const Vec& q, const Vec& tau,
              int periods) noexcept {
    for (int s = 1; s < periods; ++s) {
      const double w = static_cast<double>(s) / periods;
      // prev + w·(next − prev): exactly prev when nothing changed.
      const Vec qi = q_prev + w * (q - q_prev), ti = tau_prev + w * (tau - tau_prev);
      if (step(qi, ti) == ObserverStatus::diverged) reset(qi);
    }
  }

  [[nodiscard]] const Vec& fault_estimate() const noexcept { return fe_.fault_estimate(); }  ///< Δτ̂
  [[nodiscard]] const Alarms& alarms() const noexcept { return fe_.alarms(); }
  /// T_i of the last step (the fixed thresholds for `threshold` and `cusum`).
  [[nodiscard]] const Vec& threshold() const noexcept { return t_now_; }
  /// The adaptive kind's sqrt(σ²_i + [Φ Cov Φᵀ]_ii) of the last step (N·m).
  [[nodiscard]] const Vec& uncertainty() const noexcept { return scale_; }
  /// The filtered velocity (rad/s) and acceleration (rad/s²) estimates of
  /// the last step (adaptive and motion kinds).
  [[nodiscard]] const Vec& velocity() const noexcept { return vf_.value(); }
  [[nodiscard]] const Vec& acceleration() const noexcept { return af_.value(); }

 private:
  /// The entry of this step in the terms store, filled first with `fill`;
  /// nullptr without a store, past its end, or where its q is not this q.
  template <class Obs>
  const InertiaTerms<N>* inertia_terms(const Vec& q, const Obs& obs) noexcept {
    if constexpr (kKeepsTerms) {
      if (!terms_) return nullptr;
      const auto k = static_cast<std::size_t>(cursor_++);
      if (k >= terms_->inertia.size()) return nullptr;
      InertiaTerms<N>& e = terms_->inertia[k];
      if (fill_) obs.make_terms(q, e);
      return same_q<N>(e.q, q) ? &e : nullptr;
    } else {
      (void)q, (void)obs;
      return nullptr;
    }
  }
  ObserverStatus st_step(const Vec& q, const Vec& tau) noexcept {
    if constexpr (kKeepsTerms)
      if (const InertiaTerms<N>* e = inertia_terms(q, st_)) return st_.step(q, tau, *e);
    return st_.step(q, tau);
  }
  ObserverStatus so_step(const Vec& q, const Vec& tau) noexcept {
    if constexpr (kKeepsTerms)
      if (const InertiaTerms<N>* e = inertia_terms(q, so_)) return so_.step(q, tau, *e);
    return so_.step(q, tau);
  }
  ObserverStatus mo_step(const Vec& q, const Vec& tau) noexcept {
    if constexpr (kKeepsTerms) {
      if (terms_) {
        const auto k = static_cast<std::size_t>(cursor_++);
        if (k < terms_->momentum.size()) {
          MomentumTerms<N>& e = terms_->momentum[k];
          if (fill_) mo_.make_terms(q, e);
          if (same_q<N>(e.q, q) && same_q<N>(e.q_prev, mo_.previous_q()))
            return mo_.step(q, tau, e);
        }
      }
    }
    return mo_.step(q, tau);
  }

  /// T_i(t) from the observer's velocity estimate v at measured q.
  const Vec& thresholds(const Vec& q, const Vec& v) noexcept {
    if (decision_ == DecisionKind::threshold || decision_ == DecisionKind::cusum) return t_now_;
    const Vec& vf = vf_.step(v);
    const Vec& af = af_.step((v - v_prev_) / h_);
    v_prev_ = v;
    if (decision_ == DecisionKind::motion) {
      const double an = af.norm();
      for (int i = 0; i < N; ++i) t_now_(i) = t0_(i) + kv_(i) * std::abs(vf(i)) + ka_(i) * an;
      return t_now_;
    }
    // adaptive: s_i² = σ²_i + ‖(Φ F)_i‖², Cov = F Fᵀ.  Column k of Φ F is
    // Σ_j Φ_j F_jk, summed over j in order for every i at once (Φ's columns
    // and F's are contiguous): the sums of the row-by-row loop, in the same
    // order, so the same bits (1.6× faster on 7 joints: docs/benchmarks.md).
    model_.regressor(q, vf, af, phi_);
    const long p = factor_.rows(), r = factor_.cols();
    double s2[N], w[N];
    for (int i = 0; i < N; ++i) s2[i] = noise_(i);
    for (long k = 0; k < r; ++k) {
      const double* f = factor_.data() + k * p;
      for (int i = 0; i < N; ++i) w[i] = 0;
      for (long j = 0; j < p; ++j) {
        const double* phi = phi_.data() + j * N;
        const double fj = f[j];
        for (int i = 0; i < N; ++i) w[i] += phi[i] * fj;
      }
      for (int i = 0; i < N; ++i) s2[i] += w[i] * w[i];
    }
    for (int i = 0; i < N; ++i) {
      scale_(i) = std::sqrt(s2[i]);
      t_now_(i) = t0_(i) + c_(i) * scale_(i);
    }
    return t_now_;
  }

  void setup_decision(const ObserverConfig& c, const M& model) {
    t_now_ = c.threshold;
    const DecisionConfig& d = c.decision;
    if (d.kind == DecisionKind::adaptive || d.kind == DecisionKind::motion) t0_ = d.t0;
    if (d.kind == DecisionKind::motion) {
      kv_ = d.kv;
      ka_ = d.ka;
    }
    if (d.kind == DecisionKind::adaptive) {
      model_ = model;
      c_ = d.c;
      noise_ = d.noise_variance;
      // Cov = F Fᵀ from its eigen-decomposition (a covariance may be
      // singular); directions with no variance are dropped.
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.covariance);
      const Eigen::VectorXd ev = es.eigenvalues();
      const double top = ev.size() ? std::max(ev.maxCoeff(), 0.0) : 0.0;
      long keep = 0;
      for (long k = 0; k < ev.size(); ++k) keep += ev(k) > 1e-14 * top && top > 0;
      factor_.resize(d.covariance.rows(), keep);
      long col = 0;
      for (long k = 0; k < ev.size(); ++k)
        if (ev(k) > 1e-14 * top && top > 0)
          factor_.col(col++) = es.eigenvectors().col(k) * std::sqrt(ev(k));
      phi_.resize(N, d.covariance.rows());
      phi_.setZero();
    }
  }

  static ResidualSettings<N> settings(const ObserverConfig& c) {
    ResidualSettings<N> s;
    s.p = c.p;
    s.stages = c.filter_stages;
    s.a = c.a;
    s.threshold = c.threshold;
    s.debounce = c.debounce;
    s.hold = c.hold;
    if (c.decision.kind == DecisionKind::cusum) {
      s.cusum = true;
      s.drift = c.decision.drift;
      s.limit = c.decision.limit;
      s.bias_gain = cusum_bias_gain(c.decision.bias_time, c.sample_time);
    }
    return s;
  }
  ObserverKind kind_;
  DecisionKind decision_;
  double h_;
  SuperTwistingObserverFor<M> st_{};
  SubOptimalObserverFor<M> so_{};
  MomentumObserverFor<M> mo_{};
  FaultEstimator<N> fe_;
  // the decision's state (decision.hpp)
  Vec t_now_ = Vec::Zero(), t0_ = Vec::Zero(), c_ = Vec::Zero(), noise_ = Vec::Zero(),
      kv_ = Vec::Zero(), ka_ = Vec::Zero(), scale_ = Vec::Zero(), v_prev_ = Vec::Zero();
  FirstOrderLowPass<N> vf_, af_;
  M model_{};               ///< adaptive: the regressor Φ
  Eigen::MatrixXd factor_;  ///< adaptive: F with Cov θ̂ = F Fᵀ (allocated at construction)
  typename M::Regressor phi_;
  StepTermsStore<N>* terms_ = nullptr;  ///< use_terms
  bool fill_ = false;
  long cursor_ = 0;
};

/// The planar arm's runtime (N = 2..6, dispatched by dispatch_joints).
template <int N>
using Diagnoser = DiagnoserFor<PlanarArm<double, N>>;

}  // namespace hosmo
