/// @file
/// The one number formatter of every output (docs/formats.md, "Numbers
/// written"): files and JSON hold the shortest text that reads back as the
/// same double; time stamps on a controller's grid are written at the grid's
/// resolution; tables for people show the digits that mean something.
#pragma once

#include <string>
#include <string_view>

namespace hosmo {

/// Appends the shortest round-trip representation of `v` to `out`
/// (std::to_chars: "0.043", "1e-05", "643.2").
void append_number(std::string& out, double v);
/// The same as a string.
[[nodiscard]] std::string format_number(double v);

/// `v` to `digits` significant digits (%g) for a message or a table read by
/// people: a computed quantity, not an input to echo (use format_number).
[[nodiscard]] std::string format_significant(double v, int digits = 3);

/// The decimal places of a grid of step `h` s: the fewest d ≤ 9 with h·10^d
/// an integer (to 1e-9 relative); 9 when there is none.  0.001 → 3,
/// 0.002 → 3, 0.0005 → 4, 1 → 0.
[[nodiscard]] int grid_decimals(double h);
/// Appends `t` at `decimals` places, trailing zeros dropped, when that is
/// only a rounding artefact away from `t` (1e-12 relative): k·h on a 1 ms
/// grid is "0.043", never "0.043000000000000003".  A stamp off the grid (a
/// measured, jittered one) and decimals < 0 give the shortest round trip:
/// nothing measured is lost.
void append_stamp(std::string& out, double t, int decimals);

/// A value with its standard deviation for a table read by people: both to
/// the decimal place of the deviation's second significant digit, e.g.
/// (12.34567, 0.0123) → "12.346", "0.012".  Widths are the caller's.
struct Rounded {
  std::string value, deviation;
};
[[nodiscard]] Rounded round_to_deviation(double value, double deviation);

}  // namespace hosmo
