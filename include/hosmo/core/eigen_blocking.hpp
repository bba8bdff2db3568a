/// @file
/// The same bytes on every machine.  Eigen sizes the blocks of its large
/// matrix products (GEMM, the blocked Householder QR) from the CPU's cache
/// sizes, which it reads with cpuid, and the blocking sets the order of the
/// sums.  So the last bits of identification's estimate and covariance, and
/// everything computed from them (model, observer and tuning files), moved
/// between two machines of the same kind: one reported a 32 KiB L1 data
/// cache, the other (an AMD EPYC VM) 48 KiB.  hosmo pins the sizes Eigen
/// plans with to one set, before main() runs, in every program that includes
/// a hosmo header.  Only the blocking of products of dynamic size changes;
/// fixed-size products (the runtime's step) never read these sizes.
#pragma once

#include <Eigen/Core>
#include <cstddef>

namespace hosmo {

/// The cache sizes Eigen plans its blocking with (bytes): L1 data, L2, L3.
inline constexpr std::ptrdiff_t kEigenL1 = 32 * 1024, kEigenL2 = 1024 * 1024,
                                kEigenL3 = 32 * 1024 * 1024;

/// Sets Eigen's planning cache sizes to hosmo's.  Done once before main();
/// call it again if your program sets other sizes (Eigen::setCpuCacheSizes),
/// before any thread runs a product.
inline void pin_eigen_blocking() noexcept { Eigen::setCpuCacheSizes(kEigenL1, kEigenL2, kEigenL3); }

namespace detail {
/// Static initialisation, once per program (an inline variable).
inline const bool eigen_blocking_pinned = (pin_eigen_blocking(), true);
}  // namespace detail

}  // namespace hosmo
