/// @file
/// Base (identifiable) parameters of any model of the interface, found
/// numerically (Gautier 1990): the regressor stacked over random states is
/// factored by QR with column pivoting, W Π = Q R, whose ties (residual
/// norms within a relative 1e-6) go to the lower standard index, so that
/// the choice does not depend on rounding.  Its rank r is the number of
/// base parameters; the first r pivoted columns are kept, and every other
/// standard parameter is folded into them: β = θ₁ + K θ₂ with W₂ = W₁ K, so
/// that Φ θ = Φ₁ β for every state.  β = P θ with P = combination.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "hosmo/core/model_interface.hpp"
#include "hosmo/core/planar_arm.hpp"  // RegressorExtras
#include "hosmo/core/random.hpp"

namespace hosmo {

struct BaseParameters {
  int rank = 0;                  ///< number of base parameters
  std::vector<int> independent;  ///< standard-parameter index of each base parameter
  Eigen::MatrixXd combination;   ///< P (rank × standard): β = P θ
  /// Each base parameter's name: its independent standard parameter's,
  /// with Khalil's suffix R when others are folded into it ("ZZ2R").
  std::vector<std::string> names;
  /// Each base parameter as a combination, e.g. "ZZ2 + 0.0064 M3 + ...".
  std::vector<std::string> definitions;
  std::vector<std::string> standard_names;
  /// max |R_ii| / min |R_ii| over the base columns of the column-scaled,
  /// pivoted QR: a cheap lower bound of their condition number.
  double condition_number = 0;
  RegressorExtras extras;  ///< the extras of the standard set it was found for

  /// The standard parameters that give β with every dependent one zero:
  /// Φ θ = Φ₁ β for them, so a model built from them has the same torques,
  /// B(q) and n(q, q̇) as any standard set that reduces to β.
  [[nodiscard]] Eigen::VectorXd embed(const Eigen::VectorXd& beta) const {
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(combination.cols());
    for (int i = 0; i < rank; ++i) theta(independent[static_cast<std::size_t>(i)]) = beta(i);
    return theta;
  }
};

/// From a stacked regressor W (rows: samples × joints; columns: standard
/// parameters named `names`).  `tolerance` is relative to the largest |R_ii|.
BaseParameters base_parameters_from(const Eigen::MatrixXd& W, const std::vector<std::string>& names,
                                    double tolerance = 1e-8);

/// The base set of W whose independent parameters are `independent`
/// (indices into `names`), when they are one: the chosen columns are
/// linearly independent and every other column is a combination of them
/// (to `tolerance`, relative, on unit columns).  Its combination matrix is
/// then unique.  This is how a file's own base set is read back by a build
/// whose rounding would have pivoted another way.  Throws InputError when
/// the columns are not a base set.
BaseParameters base_parameters_with(const Eigen::MatrixXd& W, const std::vector<std::string>& names,
                                    const std::vector<int>& independent, double tolerance = 1e-8);

/// The regressor stacked over `samples` states, q uniform in [lo, hi] per
/// joint, q̇ and q̈ uniform in ±velocity and ±acceleration, seeded.
template <ArmModel M>
Eigen::MatrixXd stacked_regressor(const M& model, const Eigen::VectorXd& lo,
                                  const Eigen::VectorXd& hi, double velocity, double acceleration,
                                  int samples, std::uint64_t seed) {
  constexpr int N = M::kJoints;
  const int p = model.parameter_count();
  Eigen::MatrixXd W(static_cast<long>(samples) * N, p);
  Rng rng(seed);
  typename M::Regressor Phi;
  typename M::Vec q, dq, ddq;
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < N; ++i) {
      q(i) = lo(i) + (hi(i) - lo(i)) * rng.uniform();
      dq(i) = velocity * (2 * rng.uniform() - 1);
      ddq(i) = acceleration * (2 * rng.uniform() - 1);
    }
    model.regressor(q, dq, ddq, Phi);
    W.middleRows(static_cast<long>(s) * N, N) = Phi;
  }
  return W;
}

/// Samples the model at `samples` states (stacked_regressor), seeded, and
/// finds its base set by Gautier's QR.
template <ArmModel M>
BaseParameters base_parameters(const M& model, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                               double velocity, double acceleration, int samples = 200,
                               std::uint64_t seed = 1, double tolerance = 1e-8) {
  return base_parameters_from(
      stacked_regressor(model, lo, hi, velocity, acceleration, samples, seed),
      model.parameter_names(), tolerance);
}

}  // namespace hosmo
