/// @file
/// Fault estimation and residual evaluation: Δτ̂ = ℓ * (B(q) z̄2) (eq. 20)
/// with the optional eq. (16) pre-filter on z2 and the eq. (18) low-pass ℓ,
/// and alarms r_i = |Δτ̂_i| > T_i (eq. 19) with debounce and hold.
#pragma once

#include <Eigen/Core>

#include "hosmo/core/decision.hpp"
#include "hosmo/core/filters.hpp"

namespace hosmo {

/// The eq. (16) stage counts the runtime runs: 1 (the paper's) or 2 (in
/// cascade); the one statement of the rule, for every reader.
constexpr bool valid_filter_stages(int stages) noexcept { return stages == 1 || stages == 2; }
inline constexpr const char* kFilterStagesRule =
    "must be 1 (the paper's eq. 16) or 2 (two such stages in cascade)";

template <int N>
struct ResidualSettings {
  using Vec = Eigen::Matrix<double, N, 1>;
  Vec p = Vec::Zero();          ///< eq. (16) time constant per joint (s); 0 = off
  int stages = 1;               ///< eq. (16) stages in cascade, each with time constant p: 1 or 2
  Vec a = Vec::Constant(0.15);  ///< eq. (18) coefficient per joint, 0 ≤ a < 0.2; 0 = off
  Vec threshold = Vec::Ones();  ///< T_i (N·m), > 0
  int debounce = 1;             ///< consecutive samples above T_i before the alarm rises
  int hold = 0;                 ///< samples the alarm stays up after the residual falls
  bool cusum = false;  ///< two-sided CUSUM on Δτ̂_i/T_i instead of the crossing (decision.hpp)
  Vec drift = Vec::Zero();  ///< CUSUM ν_i (in units of T_i per sample)
  Vec limit = Vec::Ones();  ///< CUSUM h_i (in units of T_i · samples), > 0
  double bias_gain = 0;     ///< CUSUM bias estimate gain κ per sample (0: none)
};

template <int N>
class FaultEstimator {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Alarms = Eigen::Matrix<bool, N, 1>;

  FaultEstimator() = default;
  FaultEstimator(const ResidualSettings<N>& s, double h) noexcept
      : s_(s), pre_(s.p, h), pre2_(s.p, h), ell_(s.a) {}

  void reset() noexcept {
    pre_.reset();
    pre2_.reset();
    ell_.reset();
    for (auto& c : count_) c.clear();
    alarm_.setConstant(false);
  }

  /// One sample from the observer's injection z2 and B(q): Δτ̂ = ℓ * (B z̄2).
  void step(const Mat& B, const Vec& z2) noexcept { step(B, z2, s_.threshold); }
  /// The same with this sample's thresholds T_i(t) (adaptive and motion kinds).
  void step(const Mat& B, const Vec& z2, const Vec& T) noexcept { evaluate(B * prefilter(z2), T); }

  /// One sample from a residual that is already a torque (momentum observer):
  /// Δτ̂ = ℓ * (filtered r), without the B(q) product.
  void step_torque(const Vec& r) noexcept { step_torque(r, s_.threshold); }
  void step_torque(const Vec& r, const Vec& T) noexcept { evaluate(prefilter(r), T); }

  [[nodiscard]] const Vec& fault_estimate() const noexcept { return est_; }  ///< Δτ̂ (N·m)
  [[nodiscard]] const Alarms& alarms() const noexcept { return alarm_; }     ///< r_i

 private:
  void evaluate(const Vec& torque, const Vec& T) noexcept {
    est_ = ell_.step(torque);  // eq. (20)
    for (int i = 0; i < N; ++i) {
      const bool over =
          s_.cusum ? count_[i].cusum(est_(i) / T(i), s_.drift(i), s_.limit(i), s_.bias_gain)
                   : std::abs(est_(i)) > T(i);  // eq. (19)
      alarm_(i) = count_[i].step(over, s_.debounce, s_.hold);
    }
  }

  /// Eq. (16): one first-order stage, or two in cascade (the second takes
  /// the first's new output), each z̄ ← c z̄ + (1 − c) u with c = exp(−h/p).
  const Vec& prefilter(const Vec& u) noexcept {
    const Vec& once = pre_.step(u);
    return s_.stages > 1 ? pre2_.step(once) : once;
  }

  ResidualSettings<N> s_{};
  FirstOrderLowPass<N> pre_{}, pre2_{};
  FifthOrderLowPass<N> ell_{};
  Vec est_ = Vec::Zero();
  AlarmCounter count_[N] = {};
  Alarms alarm_ = Alarms::Constant(false);
};

}  // namespace hosmo
