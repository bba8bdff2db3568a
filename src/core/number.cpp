/// @file
/// The one number formatter (see hosmo/core/number.hpp).
#include "hosmo/core/number.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace hosmo {

void append_number(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;  // 32 characters hold every double's shortest form
  out.append(buf, ptr);
}

std::string format_number(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

std::string format_significant(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

int grid_decimals(double h) {
  if (!(h > 0) || !std::isfinite(h)) return 9;
  double scaled = h;
  for (int d = 0; d <= 9; ++d, scaled *= 10) {
    const double r = std::round(scaled);
    if (r >= 1 && std::abs(scaled - r) <= 1e-9 * scaled) return d;
  }
  return 9;
}

void append_stamp(std::string& out, double t, int decimals) {
  if (decimals < 0 || !std::isfinite(t)) return append_number(out, t);
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, t, std::chars_format::fixed, decimals);
  if (ec != std::errc()) return append_number(out, t);
  std::string_view s(buf, static_cast<std::size_t>(ptr - buf));
  if (s.find('.') != std::string_view::npos) {
    while (s.back() == '0') s.remove_suffix(1);
    if (s.back() == '.') s.remove_suffix(1);
  }
  if (s == "-0") s = "0";
  // Only a rounding artefact is removed: a stamp off the grid (a measured,
  // jittered one) keeps every digit.
  double back = 0;
  std::from_chars(s.data(), s.data() + s.size(), back);
  if (std::abs(back - t) > 1e-12 * std::max(1.0, std::abs(t))) return append_number(out, t);
  out.append(s);
}

Rounded round_to_deviation(double value, double deviation) {
  Rounded r;
  if (!std::isfinite(value)) return {format_number(value), format_number(deviation)};
  if (!(deviation > 0) || !std::isfinite(deviation)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", value);
    return {buf, deviation == 0 ? "0" : format_number(deviation)};
  }
  // The place of the deviation's second significant digit.
  const int place = static_cast<int>(std::floor(std::log10(deviation))) - 1;
  char buf[64];
  if (place < 0) {
    const int d = std::min(-place, 17);
    std::snprintf(buf, sizeof buf, "%.*f", d, value);
    r.value = buf;
    std::snprintf(buf, sizeof buf, "%.*f", d, deviation);
    r.deviation = buf;
  } else {
    const double unit = std::pow(10.0, place);
    std::snprintf(buf, sizeof buf, "%.0f", std::round(value / unit) * unit);
    r.value = buf;
    std::snprintf(buf, sizeof buf, "%.0f", std::round(deviation / unit) * unit);
    r.deviation = buf;
  }
  if (r.value == "-0" || r.value.find_first_not_of("-0.") == std::string::npos)
    r.value = r.value.front() == '-' ? r.value.substr(1) : r.value;
  return r;
}

}  // namespace hosmo
