/// @file
/// Portable, seeded random numbers: the same seed gives the same stream with
/// every compiler and standard library (std::normal_distribution does not).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace hosmo {

/// mt19937_64 with a hand-written uniform and Box–Muller normal.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  /// Standard normal (Box–Muller, both values used).
  double normal() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    double u1 = 0.0;
    do u1 = uniform();
    while (u1 <= 0.0);
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    have_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  /// A child stream, decorrelated from this one (for independent noise sources).
  Rng split() { return Rng(gen_() ^ 0x9E3779B97F4A7C15ULL); }

 private:
  std::mt19937_64 gen_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace hosmo
