/// @file
/// Small fixed-size dense solves for the runtime step (Eigen only).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hosmo {

/// True when every entry of `v` is finite: Eigen's allFinite(), in one pass
/// of multiply-adds.  x·0 is 0 for a finite x and NaN for ±∞ or NaN (IEEE
/// 754, without -ffast-math), and a NaN survives the sum.  Eigen's form
/// ((v − v) == (v − v)).all() was not inlined and took 5 % of a 7-joint
/// Sub-Optimal replay (docs/benchmarks.md).
template <class Derived>
[[nodiscard]] inline bool all_finite(const Eigen::MatrixBase<Derived>& v) noexcept {
  typename Derived::Scalar acc(0);
  for (Eigen::Index i = 0; i < v.size(); ++i) acc += v.coeff(i) * typename Derived::Scalar(0);
  return acc == acc;
}

/// The LDLᵀ factor (no square roots) of a symmetric positive definite
/// N × N matrix, N ≥ 4, kept so that several right-hand sides, or several
/// replays of one log (the tuner), share one factorisation: factor(A) then
/// solve(b) is cholesky_solve<N>(A, b) bit for bit.  L is the strict lower
/// triangle of the unit lower factor, packed by rows: L_ij (i > j) at
/// i(i − 1)/2 + j.  A matrix that is not positive definite gives non-finite
/// entries.  Trivially copyable, noexcept, no allocation.
template <int N>
struct InertiaFactor {
  static_assert(N >= 4, "N <= 3 solves by the adjugate (cholesky_solve)");
  double L[N * (N - 1) / 2];
  double inv_d[N];

  void factor(const Eigen::Matrix<double, N, N>& A) noexcept {
    double d[N];
    for (int j = 0; j < N; ++j) {
      double dj = A(j, j);
      for (int k = 0; k < j; ++k) dj -= at(j, k) * at(j, k) * d[k];
      d[j] = dj;
      inv_d[j] = dj > 0 ? 1.0 / dj : std::nan("");
      for (int i = j + 1; i < N; ++i) {
        double t = A(i, j);
        for (int k = 0; k < j; ++k) t -= at(i, k) * at(j, k) * d[k];
        L[i * (i - 1) / 2 + j] = t * inv_d[j];  // L_ij = (A_ij − Σ L_ik L_jk d_k) / d_j
      }
    }
  }

  [[nodiscard]] Eigen::Matrix<double, N, 1> solve(
      const Eigen::Matrix<double, N, 1>& b) const noexcept {
    Eigen::Matrix<double, N, 1> x;
    double y[N];
    for (int i = 0; i < N; ++i) {  // L y = b
      double t = b(i);
      for (int k = 0; k < i; ++k) t -= at(i, k) * y[k];
      y[i] = t;
    }
    for (int i = N - 1; i >= 0; --i) {  // D Lᵀ x = y
      double t = y[i] * inv_d[i];
      for (int k = i + 1; k < N; ++k) t -= at(k, i) * x(k);
      x(i) = t;
    }
    return x;
  }

 private:
  [[nodiscard]] double at(int i, int j) const noexcept { return L[i * (i - 1) / 2 + j]; }
};

/// x = A⁻¹ b for a symmetric positive definite N × N matrix (lower triangle
/// read), fully unrolled for fixed N.  N ≤ 3: the adjugate over the
/// determinant (one division, no dependency chain); larger N: LDLᵀ without
/// square roots.  About a quarter of the time of Eigen's generic LLT at
/// N = 3, which the observer step spends on B(q)⁻¹.  A matrix that is not
/// positive definite gives non-finite entries (the step then reports it).
/// noexcept, no allocation.
template <int N>
[[nodiscard]] inline Eigen::Matrix<double, N, 1> cholesky_solve(
    const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, 1>& b) noexcept {
  Eigen::Matrix<double, N, 1> x;
  if constexpr (N == 2) {
    const double a = A(0, 0), c = A(1, 0), d = A(1, 1);
    const double det = a * d - c * c;
    const double inv = det > 0 && a > 0 ? 1.0 / det : std::nan("");
    x(0) = (d * b(0) - c * b(1)) * inv;
    x(1) = (a * b(1) - c * b(0)) * inv;
  } else if constexpr (N == 3) {
    const double a = A(0, 0), d = A(1, 0), e = A(2, 0), b1 = A(1, 1), f = A(2, 1), c = A(2, 2);
    // Cofactors of the symmetric matrix [[a d e] [d b1 f] [e f c]].
    const double c00 = b1 * c - f * f, c01 = e * f - d * c, c02 = d * f - b1 * e;
    const double c11 = a * c - e * e, c12 = d * e - a * f, c22 = a * b1 - d * d;
    const double det = a * c00 + d * c01 + e * c02;
    // Sylvester: positive leading minors a, c22 and det.
    const double inv = det > 0 && a > 0 && c22 > 0 ? 1.0 / det : std::nan("");
    x(0) = (c00 * b(0) + c01 * b(1) + c02 * b(2)) * inv;
    x(1) = (c01 * b(0) + c11 * b(1) + c12 * b(2)) * inv;
    x(2) = (c02 * b(0) + c12 * b(1) + c22 * b(2)) * inv;
  } else {
    InertiaFactor<N> f;
    f.factor(A);
    x = f.solve(b);
  }
  return x;
}

}  // namespace hosmo
