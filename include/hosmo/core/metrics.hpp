/// @file
/// The one definition of NRMSE that every hosmo output uses (docs/formats.md,
/// "Metrics"):
///
///     NRMSE = √( (1/m) Σ_k (x̂_k − x_k)² ) / max_k |x_k|
///
/// the root-mean-square error of an estimate x̂ of a reference x, divided by
/// the reference's peak magnitude.  The fault estimate's NRMSE (evaluate,
/// tune, the report) takes x = the true Δτ_i of one fault event; a torque
/// prediction's (identify's fit and validation records, predict, the report)
/// takes x = the measured τ_i of one log.  The peak, not the range or the
/// standard deviation, is what stays defined for a constant reference (an
/// abrupt fault).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace hosmo {

/// Running sums of one NRMSE.
struct Nrmse {
  double sum_squared_error = 0.0;
  long samples = 0;
  double peak = 0.0;  ///< max |reference|

  /// One sample that counts towards the error and the peak.
  void add(double estimate, double reference) noexcept {
    add_error(estimate, reference);
    add_reference(reference);
  }
  /// A sample that counts towards the error only.
  void add_error(double estimate, double reference) noexcept {
    sum_squared_error += (estimate - reference) * (estimate - reference);
    ++samples;
  }
  /// A sample that counts towards the peak only (for example the fault's
  /// transient, scored after a settling time but normalised by its peak).
  void add_reference(double reference) noexcept { peak = std::max(peak, std::abs(reference)); }

  /// The NRMSE; NaN when it is not defined (no sample, or a zero or
  /// subnormal peak that does not normalise).
  [[nodiscard]] double value() const noexcept {
    if (samples <= 0 || !(peak > 0)) return std::numeric_limits<double>::quiet_NaN();
    const double v = std::sqrt(sum_squared_error / static_cast<double>(samples)) / peak;
    return std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
  }
};

}  // namespace hosmo
