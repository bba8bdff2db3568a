/// @file
/// Estimators of θ in Y = Φθ + V (paper eq. (27)): ordinary least squares
/// (QR), weighted least squares with per-joint noise variances (Gautier), and
/// Maximum Likelihood with Ceres (Gaussian noise, per-joint variances
/// estimated jointly with θ), with the parameter covariance from Ceres'
/// Covariance and identifiability diagnostics.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hosmo/core/robot.hpp"
#include "hosmo/ident/preprocess.hpp"

namespace hosmo {

/// The stacked regression: rows are (sample k, joint i) → row k·n + i.
struct Regression {
  int joints = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A;  ///< Φ stacked
  Eigen::VectorXd y;                                                         ///< τ stacked
  std::vector<long> log_start;  ///< first sample of each log (for correlations)
  [[nodiscard]] long samples() const { return joints ? y.size() / joints : 0; }
};

/// Builds Φ and τ for `robot` with `extras` from preprocessed logs.
Regression build_regression(const RobotDescription& robot, const RegressorExtras& extras,
                            const std::vector<PreprocessedLog>& logs);

enum class Method { ols, wls, ml, eiv };
const char* method_name(Method m);

struct EstimateOptions {
  Method method = Method::ml;
  int max_iterations = 50;   ///< ML: alternations of θ and noise variance
  double tolerance = 1e-8;   ///< ML: relative change of every σ_i to stop
  int correlation_lag = -1;  ///< lags of residual correlation in the covariance; −1 = automatic
  double rank_tolerance =
      1e-9;  ///< σ_min/σ_max of the column-scaled Φ below which it is rank deficient
  /// Per-joint torque noise variances known beforehand (for example from the
  /// spread between periods): WLS and ML then weight with them instead of
  /// estimating the variances.  Empty: estimate.
  Eigen::VectorXd known_noise_variance;
  /// A Gaussian prior θ_j ~ N(prior_mean_j, prior_variance_j) (MAP, method
  /// ml only): a parameter with prior variance > 0 is held by it where the
  /// logs do not excite it, instead of making the fit rank deficient.  Empty,
  /// or a variance of 0: no prior on that parameter.
  Eigen::VectorXd prior_mean, prior_variance;
};

/// Identifiability of θ from Φ.
struct Identifiability {
  int rank = 0;
  double condition_number = 0.0;           ///< of Φ with unit-norm columns
  std::vector<std::string> unidentified;   ///< parameters in the numerical null space
  std::string advice;                      ///< what motion would excite them
  std::vector<std::string> held_by_prior;  ///< of those, the ones a prior holds (MAP)
};

struct Estimate {
  Eigen::VectorXd theta;
  Eigen::MatrixXd covariance;        ///< Cov θ̂ (sandwich with residual correlation, see docs)
  Eigen::MatrixXd covariance_white;  ///< Ceres' (ΦᵀWΦ)⁻¹: valid for white residuals
  Eigen::VectorXd noise_variance;    ///< per joint (N²m²), of the regression residual
  Identifiability identifiability;
  int iterations = 0;
  int correlation_lag = 0;
  Method method = Method::ml;
};

/// Estimates θ.  Throws InputError when Φ is rank deficient (naming the
/// unidentifiable parameters and the motion that would excite them) or when
/// there are fewer equations than parameters.
Estimate estimate(const Regression& reg, const std::vector<std::string>& names,
                  const EstimateOptions& options);

/// Rank and conditioning of Φ (no throw).
Identifiability analyse_identifiability(const Regression& reg,
                                        const std::vector<std::string>& names,
                                        double rank_tolerance);

/// Errors-in-variables Maximum Likelihood (after Olsen, Swevers and Verdonck):
/// white noise of variance `position_noise_variance` (rad², per joint) on the
/// logged positions reaches q, q̇, q̈ through the preprocessing (each log's
/// `derivative_noise_gain`), so sample k's torque error has covariance
/// C_k = C_τ + J_k C_x,k J_kᵀ with J_k = ∂(Φθ)/∂(q, q̇, q̈) (autodiff).
/// Iterates θ (whitened least squares) and C_k from the ML start until θ
/// settles.  C_τ is `options.known_noise_variance` or estimated.
Estimate estimate_errors_in_variables(const RobotDescription& robot, const RegressorExtras& extras,
                                      const std::vector<PreprocessedLog>& logs,
                                      const std::vector<std::string>& names,
                                      const EstimateOptions& options,
                                      const Eigen::VectorXd& position_noise_variance);

/// Moving-block bootstrap of the stacked regression: `runs` re-fits on
/// samples resampled in blocks of `block` consecutive samples (so residual
/// correlation survives), seeded.  Returns one θ per run (columns).
/// `parallel_for(count, f)` runs f(0..count-1), in any order or at once
/// (empty: one after another); the result does not depend on it, since the
/// resampling is drawn first, in order, from the one seeded stream.
using ParallelFor = std::function<void(long, const std::function<void(long)>&)>;
Eigen::MatrixXd bootstrap(const Regression& reg, const std::vector<std::string>& names,
                          const EstimateOptions& options, int runs, long block, std::uint64_t seed,
                          const ParallelFor& parallel_for = {});

/// Prediction quality of θ on a regression.
struct Validation {
  std::string source;
  Eigen::VectorXd relative_error;   ///< ‖τ_i − Φ_iθ‖ / ‖τ_i‖ per joint
  double relative_error_total = 0;  ///< ‖τ − Φθ‖ / ‖τ‖
  Eigen::VectorXd nrmse;  ///< RMSE_i / max |τ_i| (hosmo/core/metrics.hpp); NaN if τ_i ≡ 0
};
Validation validate(const Regression& reg, const Eigen::VectorXd& theta);

}  // namespace hosmo
