/// @file
/// The deployable runtime: an observer (Super-Twisting, Sub-Optimal or
/// momentum) with fault estimation (eq. 20) and alarms (eq. 19), built once
/// from a validated plain config and stepped at the control rate.
#pragma once

#include <Eigen/Core>
#include <string>

#include "hosmo/core/momentum.hpp"
#include "hosmo/core/residual.hpp"
#include "hosmo/core/robot.hpp"
#include "hosmo/core/sub_optimal.hpp"
#include "hosmo/core/super_twisting.hpp"

namespace hosmo {

enum class ObserverKind { super_twisting, sub_optimal, momentum };
const char* observer_kind_name(ObserverKind k) noexcept;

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
  Eigen::VectorXd a;              ///< eq. (18) coefficient per joint, 0 ≤ a < 0.2
  Eigen::VectorXd threshold;      ///< T_i (N·m)
  int debounce = 1;               ///< consecutive samples over T_i to raise the alarm
  int hold = 0;                   ///< samples the alarm stays up after
  double divergence_bound = 1.0;  ///< |e1| (rad) beyond which the step reports `diverged`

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
      : kind_(c.kind), fe_(settings(c), c.sample_time) {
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
  }

  /// One control period: measured q, commanded τ.  Allocation-free.
  ObserverStatus step(const Vec& q, const Vec& tau) noexcept {
    ObserverStatus s = ObserverStatus::ok;
    switch (kind_) {
      case ObserverKind::super_twisting:
        s = st_.step(q, tau);
        if (s != ObserverStatus::non_finite_input) fe_.step(st_.inertia(), st_.injection());
        break;
      case ObserverKind::sub_optimal:
        s = so_.step(q, tau);
        if (s != ObserverStatus::non_finite_input) fe_.step(so_.inertia(), so_.injection());
        break;
      case ObserverKind::momentum:
        s = mo_.step(q, tau);
        if (s != ObserverStatus::non_finite_input) fe_.step_torque(mo_.residual());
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

 private:
  static ResidualSettings<N> settings(const ObserverConfig& c) {
    ResidualSettings<N> s;
    s.p = c.p;
    s.a = c.a;
    s.threshold = c.threshold;
    s.debounce = c.debounce;
    s.hold = c.hold;
    return s;
  }
  ObserverKind kind_;
  SuperTwistingObserverFor<M> st_{};
  SubOptimalObserverFor<M> so_{};
  MomentumObserverFor<M> mo_{};
  FaultEstimator<N> fe_;
};

/// The planar arm's runtime (N = 2..6, dispatched by dispatch_joints).
template <int N>
using Diagnoser = DiagnoserFor<PlanarArm<double, N>>;

}  // namespace hosmo
