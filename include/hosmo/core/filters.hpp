/// @file
/// The runtime's low-pass filters: eq. (16) p·ż̄ + z̄ = z (first order, exact
/// zero-order-hold discretisation) and eq. (18) read as the unit-DC-gain
/// fifth-order IIR y_k = b·u_k + a·(y_{k−1} + … + y_{k−5}), b = 1 − 5a.
/// Fixed-size, allocation-free, noexcept.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hosmo {

/// Eq. (16), per joint: z̄_{k+1} = c z̄_k + (1 − c) z_k with c = exp(−h/p);
/// p = 0 passes the input through.
template <int N>
class FirstOrderLowPass {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  FirstOrderLowPass() = default;
  /// Precondition: p ≥ 0, h > 0.
  FirstOrderLowPass(const Vec& p, double h) noexcept {
    for (int i = 0; i < N; ++i) c_(i) = p(i) > 0 ? std::exp(-h / p(i)) : 0.0;
  }
  void reset(const Vec& value = Vec::Zero()) noexcept { y_ = value; }
  const Vec& step(const Vec& u) noexcept {
    y_ = c_.cwiseProduct(y_) + (Vec::Ones() - c_).cwiseProduct(u);
    return y_;
  }
  [[nodiscard]] const Vec& value() const noexcept { return y_; }

 private:
  Vec c_ = Vec::Zero(), y_ = Vec::Zero();
};

/// Eq. (18) as a discrete filter, per joint:
/// y_k = b u_k + a (y_{k−1} + y_{k−2} + y_{k−3} + y_{k−4} + y_{k−5}), b = 1 − 5a,
/// so the DC gain is 1; stable for 0 ≤ a < 0.2 (all poles inside the unit
/// circle: the denominator 1 − a(z⁻¹ + … + z⁻⁵) has no root with |z| ≥ 1
/// when 5a < 1).  a = 0 passes the input through.
template <int N>
class FifthOrderLowPass {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  FifthOrderLowPass() = default;
  /// Precondition: 0 ≤ a(i) < 0.2.
  explicit FifthOrderLowPass(const Vec& a) noexcept : a_(a), b_(Vec::Ones() - 5.0 * a) {}
  void reset(const Vec& value = Vec::Zero()) noexcept {
    for (auto& h : hist_) h = value;
    head_ = 0;
  }
  const Vec& step(const Vec& u) noexcept {
    // The five-term sum is recomputed each step (a running sum would drift by
    // rounding over hours of operation).
    const Vec sum = hist_[0] + hist_[1] + hist_[2] + hist_[3] + hist_[4];
    y_ = b_.cwiseProduct(u) + a_.cwiseProduct(sum);
    hist_[head_] = y_;
    head_ = (head_ + 1) % 5;
    return y_;
  }
  [[nodiscard]] const Vec& value() const noexcept { return y_; }

 private:
  Vec a_ = Vec::Zero(), b_ = Vec::Ones(), y_ = Vec::Zero();
  Vec hist_[5] = {Vec::Zero(), Vec::Zero(), Vec::Zero(), Vec::Zero(), Vec::Zero()};
  int head_ = 0;
};

}  // namespace hosmo
