/// @file
/// Butterworth design and zero-phase filtering (see filter.hpp).
#include "hosmo/ident/filter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "hosmo/core/number.hpp"

namespace hosmo {

std::vector<Biquad> butterworth_lowpass(int order, double cutoff_hz, double fs_hz) {
  if (order < 1 || order > 12) throw std::invalid_argument("Butterworth order must be 1..12");
  if (!(fs_hz > 0)) throw std::invalid_argument("sampling rate must be positive");
  if (!(cutoff_hz > 0 && cutoff_hz < 0.5 * fs_hz))
    throw std::invalid_argument("cut-off " + format_number(cutoff_hz) +
                                " Hz must lie between 0 and Nyquist (" +
                                std::to_string(0.5 * fs_hz) + " Hz)");
  const double K = std::tan(M_PI * cutoff_hz / fs_hz);
  std::vector<Biquad> sos;
  for (int k = 1; k <= order / 2; ++k) {
    const double th = M_PI * (2.0 * k - 1.0) / (2.0 * order);
    const double a0 = 1.0 + 2.0 * K * std::sin(th) + K * K;
    Biquad s;
    s.b = {K * K / a0, 2 * K * K / a0, K * K / a0};
    s.a = {1.0, 2.0 * (K * K - 1.0) / a0, (1.0 - 2.0 * K * std::sin(th) + K * K) / a0};
    sos.push_back(s);
  }
  if (order % 2) {
    Biquad s;
    s.b = {K / (1 + K), K / (1 + K), 0.0};
    s.a = {1.0, (K - 1) / (K + 1), 0.0};
    sos.push_back(s);
  }
  return sos;
}

std::complex<double> frequency_response(const std::vector<Biquad>& sos, double f_hz, double fs_hz) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * M_PI * f_hz / fs_hz), z2 = z1 * z1;
  std::complex<double> h = 1.0;
  for (const auto& s : sos)
    h *= (s.b[0] + s.b[1] * z1 + s.b[2] * z2) / (1.0 + s.a[1] * z1 + s.a[2] * z2);
  return h;
}

int filtfilt_padding(const std::vector<Biquad>& sos) {
  int zb = 0, za = 0;
  for (const auto& s : sos) zb += s.b[2] == 0.0, za += s.a[2] == 0.0;
  return 3 * (2 * static_cast<int>(sos.size()) + 1 - std::min(zb, za));
}

namespace {

/// Steady-state state of each section for a unit step (lfilter_zi per section,
/// scaled by the DC gain of the sections before it).
std::vector<std::array<double, 2>> steady_state(const std::vector<Biquad>& sos) {
  std::vector<std::array<double, 2>> zi(sos.size());
  double scale = 1.0;
  for (std::size_t i = 0; i < sos.size(); ++i) {
    const auto& s = sos[i];
    const double B0 = s.b[1] - s.a[1] * s.b[0], B1 = s.b[2] - s.a[2] * s.b[0];
    const double z0 = (B0 + B1) / (1.0 + s.a[1] + s.a[2]);
    zi[i] = {scale * z0, scale * (B1 - s.a[2] * z0)};
    scale *= (s.b[0] + s.b[1] + s.b[2]) / (1.0 + s.a[1] + s.a[2]);
  }
  return zi;
}

void run(const std::vector<Biquad>& sos, std::vector<double>& x,
         std::vector<std::array<double, 2>> z) {
  for (double& v : x) {
    double u = v;
    for (std::size_t i = 0; i < sos.size(); ++i) {
      const auto& s = sos[i];
      const double y = s.b[0] * u + z[i][0];
      z[i][0] = s.b[1] * u - s.a[1] * y + z[i][1];
      z[i][1] = s.b[2] * u - s.a[2] * y;
      u = y;
    }
    v = u;
  }
}

}  // namespace

std::vector<double> filter_causal(const std::vector<Biquad>& sos, const std::vector<double>& x) {
  std::vector<double> y = x;
  run(sos, y, std::vector<std::array<double, 2>>(sos.size(), {0.0, 0.0}));
  return y;
}

std::vector<double> filtfilt(const std::vector<Biquad>& sos, const std::vector<double>& x) {
  const int edge = filtfilt_padding(sos);
  const auto n = static_cast<long>(x.size());
  if (n <= edge)
    throw std::invalid_argument("signal has " + std::to_string(n) +
                                " samples; filtfilt needs more than " + std::to_string(edge));
  std::vector<double> ext;
  ext.reserve(static_cast<std::size_t>(n + 2 * edge));
  for (long i = edge; i >= 1; --i) ext.push_back(2 * x[0] - x[static_cast<std::size_t>(i)]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (long i = 1; i <= edge; ++i)
    ext.push_back(2 * x[static_cast<std::size_t>(n - 1)] - x[static_cast<std::size_t>(n - 1 - i)]);
  const auto zi = steady_state(sos);
  auto scaled = [&](double v) {
    auto z = zi;
    for (auto& s : z) s[0] *= v, s[1] *= v;
    return z;
  };
  run(sos, ext, scaled(ext.front()));
  std::reverse(ext.begin(), ext.end());
  run(sos, ext, scaled(ext.front()));
  std::reverse(ext.begin(), ext.end());
  return std::vector<double>(ext.begin() + edge, ext.begin() + edge + n);
}

}  // namespace hosmo
