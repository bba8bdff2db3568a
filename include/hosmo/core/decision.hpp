/// @file
/// The decision that turns a fault estimate Δτ̂ into alarms (docs/observers.md,
/// "Decision kinds"):
/// - `threshold`: |Δτ̂_i| > T_i, the paper's eq. (19);
/// - `adaptive`: |Δτ̂_i| > T0_i + c_i·sqrt(σ²_i + [Φ Cov(θ̂) Φᵀ]_ii), Φ the
///   regressor at the measured q and the observer's velocity and
///   acceleration estimates: the spread that parameter error causes there;
/// - `motion`: |Δτ̂_i| > T0_i + kv_i·|q̇_i| + ka_i·‖q̈‖;
/// - `cusum`: g_i ← min(2h_i, max(0, g_i + |Δτ̂_i|/T_i − ν_i)), alarm while
///   g_i > h_i (Page's one-sided CUSUM on the normalised residual).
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
  double g = 0;  ///< CUSUM statistic (cusum kind only)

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

  /// The CUSUM update with z = |Δτ̂|/T, drift ν and limit h; true when g > h.
  /// The statistic is capped at 2h, so that an alarm falls within h/ν
  /// samples of the residual going quiet.
  bool cusum(double z, double drift, double limit) noexcept {
    g = std::min(2.0 * limit, std::max(0.0, g + z - drift));
    return g > limit;
  }
};

}  // namespace hosmo
