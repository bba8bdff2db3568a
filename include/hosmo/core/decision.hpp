/// @file
/// The decision that turns a fault estimate Δτ̂ into alarms (docs/observers.md,
/// "Decision kinds"):
/// - `threshold`: |Δτ̂_i| > T_i, the paper's eq. (19);
/// - `adaptive`: |Δτ̂_i| > T0_i + c_i·sqrt(σ²_i + [Φ Cov(θ̂) Φᵀ]_ii), Φ the
///   regressor at the measured q and the observer's velocity and
///   acceleration estimates: the spread that parameter error causes there;
/// - `motion`: |Δτ̂_i| > T0_i + kv_i·|q̇_i| + ka_i·‖q̈‖;
/// - `cusum`: Page's two-sided CUSUM on the normalised signed residual
///   u_i = Δτ̂_i/T_i less a slow estimate b_i of its bias (model error):
///   g⁺ ← min(2h, max(0, g⁺ + (u − b) − ν)), g⁻ ← min(2h, max(0, g⁻ − (u − b) − ν)),
///   alarm while max(g⁺, g⁻) > h; b ← b + κ(u − b) while no alarm is up and
///   the statistic is not over (κ = h_sample/bias_time, 0: no bias estimate).
/// Debounce and hold apply to every kind.  The per-joint rules here are the
/// one definition the runtime (FaultEstimator) and the tuner's offline
/// alarms (alarms_from_estimate) share.  Allocation-free, noexcept.
#pragma once

#include <algorithm>
#include <cmath>

namespace hosmo {

enum class DecisionKind { threshold, adaptive, motion, cusum };

/// The smallest CUSUM limit calibration sets (in units of T_i · samples):
/// below it one sample a hair over the drift would alarm.
inline constexpr double kCusumMinLimit = 0.05;

/// Debounce and hold of one joint's alarm (eq. 19's r_i).
struct AlarmCounter {
  int above = 0;  ///< consecutive samples over
  int held = 0;   ///< hold samples left
  bool on = false;
  double g = 0;      ///< CUSUM statistic g⁺ (cusum kind only)
  double g_neg = 0;  ///< CUSUM statistic g⁻
  double bias = 0;   ///< the CUSUM's bias estimate b (in units of T)

  void clear() noexcept { *this = AlarmCounter{}; }

  /// One sample with `over` the raw decision; returns the alarm.
  bool step(bool over, int debounce, int hold) noexcept {
    above = over ? above + 1 : 0;
    if (above >= debounce) {
      on = true;
      held = hold;
    } else if (held > 0) {
      --held;
    } else {
      on = false;
    }
    return on;
  }

  /// The CUSUM update with u = Δτ̂/T (signed), drift ν, limit h and bias
  /// gain κ; true when max(g⁺, g⁻) > h.  The statistics are capped at 2h, so
  /// that an alarm falls within about h/ν samples of the residual going
  /// quiet.  The bias estimate is frozen while an alarm is up or the
  /// statistic is over, so that a fault is not learnt as bias.  (So an
  /// alarm raised by a model bias above the drift, e.g. unmodelled friction
  /// after a reset, can hold: docs/observers.md, Limitation.)
  bool cusum(double u, double drift, double limit, double bias_gain) noexcept {
    const double r = u - bias;
    g = std::min(2.0 * limit, std::max(0.0, g + r - drift));
    g_neg = std::min(2.0 * limit, std::max(0.0, g_neg - r - drift));
    const bool over = std::max(g, g_neg) > limit;
    if (!over && !on) bias += bias_gain * (u - bias);
    return over;
  }
  /// max(g⁺, g⁻).
  [[nodiscard]] double statistic() const noexcept { return std::max(g, g_neg); }
};

}  // namespace hosmo
