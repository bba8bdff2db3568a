/// @file
/// Communicator helpers: the error check and the split of runs over ranks.
#include "hosmo/tune/communicator.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "hosmo/core/error.hpp"

namespace hosmo {

void Communicator::check(const std::string& error) {
  if (size() == 1) {
    if (!error.empty()) throw InputError(error);
    return;
  }
  Eigen::VectorXd flag(1);
  flag(0) = error.empty() ? 0.0 : 1.0;
  max(flag);
  if (flag(0) == 0.0) return;
  for (const std::string& e : all_gather(error))
    if (!e.empty()) throw InputError(e);
}

std::string numerics_fingerprint() {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a over the results' bytes
  auto mix = [&h](double v) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    for (int k = 0; k < 8; ++k) {
      h ^= (b >> (8 * k)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  for (int i = 0; i < 16384; ++i) {
    const double x = -8.0 + (i + 0.5) / 1024.0;  // exact, in (−8, 8)
    mix(std::sin(x));
    mix(std::cos(x));
    mix(std::tan(x));
    mix(std::exp(x));
    mix(std::log(std::abs(x)));
    mix(std::tanh(x));
    mix(std::atan2(x, 1.5));
    mix(std::pow(std::abs(x), 1.5));
    // Those that glibc also has CPU-specific code for, which hosmo, Ceres
    // or NLopt may call (asin and acos share theirs), and log10.
    mix(std::atan(x));
    mix(std::asin(x / 8.0));
    mix(std::acos(x / 8.0));
    mix(std::log2(std::abs(x)));
    mix(std::log10(std::abs(x)));
    mix(std::expm1(x / 8.0));
    mix(std::log1p(x / 8.0 + 0.5));
  }
  // Whether this build fuses a·b + c into one rounding (-mfma, -march=
  // x86-64-v3 and up contract it): (1 + 2⁻³⁰)(1 − 2⁻³⁰) − 1 is 0 rounded
  // twice and −2⁻⁶⁰ fused.  Loaded through volatile, so not folded.
  volatile double a = 1.0 + 0x1p-30, b = 1.0 - 0x1p-30, c = -1.0;
  const double ab = a, bb = b, cb = c;
  const bool fused = ab * bb + cb != 0.0;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return "Eigen vectors of " + std::to_string(EIGEN_MAX_ALIGN_BYTES) + " bytes, a*b+c " +
         (fused ? "fused" : "unfused") + ", libm " + hex;
}

void check_same_numerics(Communicator& comm, const std::string& numerics,
                         const std::string& where) {
  if (comm.size() == 1) return;
  // One collective: each rank's line and host, split at the 0x1F between
  // them (a fingerprint line has none).
  const std::vector<std::string> lines = comm.all_gather(numerics + '\x1f' + where);
  std::vector<std::string> numbers, places;
  for (const std::string& l : lines) {
    const std::size_t cut = l.find('\x1f');
    numbers.push_back(l.substr(0, cut));
    places.push_back(l.substr(cut + 1));
  }
  for (std::size_t r = 1; r < numbers.size(); ++r) {
    if (numbers[r] == numbers[0]) continue;
    throw std::runtime_error(
        "the MPI ranks would not compute the same numbers: rank " + std::to_string(r) + " (" +
        places[r] + ": " + numbers[r] + ") differs from rank 0 (" + places[0] + ": " + numbers[0] +
        "). Their CPUs differ (glibc picks its libm code by the CPU, with or without FMA) or "
        "their hosmo builds do, and a tune spread over them would depend on which rank "
        "replays which run. Run every rank on one CPU type with one hosmo build (Slurm: "
        "--constraint), or run without mpirun");
  }
}

Communicator& local_communicator() {
  static LocalCommunicator c;
  return c;
}

std::vector<long> owned_runs(const std::vector<long>& weights, int rank, int ranks) {
  const long n = static_cast<long>(weights.size());
  std::vector<long> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0L);
  // Longest first, then by index: a stable order of the costs alone.
  std::stable_sort(order.begin(), order.end(), [&](long a, long b) {
    return weights[static_cast<std::size_t>(a)] > weights[static_cast<std::size_t>(b)];
  });
  std::vector<long> load(static_cast<std::size_t>(std::max(1, ranks)), 0);
  std::vector<long> mine;
  for (long i : order) {
    const auto r = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    load[static_cast<std::size_t>(r)] += std::max(1L, weights[static_cast<std::size_t>(i)]);
    if (r == rank) mine.push_back(i);
  }
  std::sort(mine.begin(), mine.end());
  return mine;
}

}  // namespace hosmo
