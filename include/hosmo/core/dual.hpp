/// @file
/// A forward-mode dual number x + ẋ ε (ε² = 0), the one autodiff type that
/// hosmo_core needs without Ceres: evaluating B(q + ε q̇) gives B and
/// Ḃ = Σ_k ∂B/∂q_k q̇_k in one pass (the momentum observer's Ḃ for models
/// without a closed form).  Only what the models use is defined.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hosmo {

struct Dual {
  double v = 0.0;  ///< value
  double d = 0.0;  ///< derivative along the seeded direction
  constexpr Dual() = default;
  constexpr Dual(double value) : v(value) {}  // NOLINT: implicit, as for double
  constexpr Dual(double value, double derivative) : v(value), d(derivative) {}
  Dual& operator+=(const Dual& o) { return v += o.v, d += o.d, *this; }
  Dual& operator-=(const Dual& o) { return v -= o.v, d -= o.d, *this; }
  Dual& operator*=(const Dual& o) { return d = d * o.v + v * o.d, v *= o.v, *this; }
  Dual& operator/=(const Dual& o) {
    d = (d * o.v - v * o.d) / (o.v * o.v);
    v /= o.v;
    return *this;
  }
};

inline Dual operator+(Dual a, const Dual& b) { return a += b; }
inline Dual operator-(Dual a, const Dual& b) { return a -= b; }
inline Dual operator*(Dual a, const Dual& b) { return a *= b; }
inline Dual operator/(Dual a, const Dual& b) { return a /= b; }
inline Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
inline Dual operator+(const Dual& a) { return a; }
inline Dual sin(const Dual& a) { return {std::sin(a.v), std::cos(a.v) * a.d}; }
inline Dual cos(const Dual& a) { return {std::cos(a.v), -std::sin(a.v) * a.d}; }

}  // namespace hosmo

namespace Eigen {
template <>
struct NumTraits<hosmo::Dual> : NumTraits<double> {
  using Real = hosmo::Dual;
  using NonInteger = hosmo::Dual;
  using Nested = hosmo::Dual;
  using Literal = hosmo::Dual;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 2,
    MulCost = 4
  };
  static inline Real epsilon() { return Real(NumTraits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(NumTraits<double>::dummy_precision()); }
  static inline int digits10() { return NumTraits<double>::digits10(); }
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<hosmo::Dual, double, BinaryOp> {
  using ReturnType = hosmo::Dual;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, hosmo::Dual, BinaryOp> {
  using ReturnType = hosmo::Dual;
};
}  // namespace Eigen
