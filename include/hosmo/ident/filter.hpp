/// @file
/// Butterworth low-pass design (second-order sections) and zero-phase
/// forward–backward filtering, following scipy's butter/sosfiltfilt
/// (docs/identification.md; reference/algorithms.md §4).
#pragma once

#include <array>
#include <complex>
#include <vector>

namespace hosmo {

/// One biquad: y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x.
struct Biquad {
  std::array<double, 3> b{1, 0, 0};
  std::array<double, 3> a{1, 0, 0};  ///< a[0] = 1
};

/// Digital Butterworth low-pass of `order` (1..12), cut-off `cutoff_hz`
/// (−3 dB) at sampling rate `fs_hz`, bilinear transform with prewarping.
/// Every section has unit DC gain.  Throws std::invalid_argument unless
/// 0 < cutoff < fs/2.
std::vector<Biquad> butterworth_lowpass(int order, double cutoff_hz, double fs_hz);

/// Frequency response H(e^{jω}) at `f_hz`.
std::complex<double> frequency_response(const std::vector<Biquad>& sos, double f_hz, double fs_hz);

/// Padding length sosfiltfilt uses: 3 (2·sections + 1 − trivial taps).
int filtfilt_padding(const std::vector<Biquad>& sos);

/// Zero-phase filtering (scipy sosfiltfilt with odd extension and steady-
/// state initial conditions).  Magnitude |H|², no phase shift.  Throws
/// std::invalid_argument when x has no more samples than the padding.
std::vector<double> filtfilt(const std::vector<Biquad>& sos, const std::vector<double>& x);

/// One causal pass with zero initial state (transposed direct form II).
std::vector<double> filter_causal(const std::vector<Biquad>& sos, const std::vector<double>& x);

}  // namespace hosmo
