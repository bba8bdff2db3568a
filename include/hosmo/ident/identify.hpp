/// @file
/// The identification pipeline as library calls (Ceres-style Options and
/// Summary): preprocessing of every log, the stacked regression, the chosen
/// estimator, noise pooling over periodic logs, errors-in-variables ML,
/// Monte Carlo repetitions (Table II) and the Estimate → ModelFile
/// conversion with its warnings.  `hosmo identify` and `hosmo predict` only
/// read the files, call these and print (docs/identification.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hosmo/core/model.hpp"
#include "hosmo/core/records.hpp"
#include "hosmo/core/robot.hpp"
#include "hosmo/ident/estimate.hpp"
#include "hosmo/ident/physical.hpp"
#include "hosmo/ident/preprocess.hpp"

namespace hosmo {

/// One logged file: its samples and where they came from (path and SHA-256
/// go into the model file's provenance).
struct LogInput {
  JointLog log;
  std::string path;
  std::string sha256;
};

struct IdentifyOptions {
  Method method = Method::ml;
  RegressorExtras extras;  ///< columns of θ beyond the paper's nine-style base
  /// `--extras auto`: choose `extras` among every combination of Coulomb,
  /// armature and offset by BIC (select_extras); `extras` is then ignored.
  bool select_extras = false;
  PreprocessOptions preprocess;  ///< shared by every log; validation logs reuse the cut-off
  /// eiv: variance of the noise on each logged position (rad²).  Empty: from
  /// the spread between periods (needs preprocess.period_s > 0).
  Eigen::VectorXd position_noise;
  /// Monte Carlo repetitions of the fit (0: none; otherwise ≥ 2).
  int monte_carlo = 0;
  std::uint64_t seed = 1;  ///< of the Monte Carlo runs: run r uses seed + r
  /// Monte Carlo by re-simulation: a fault-free log for a seed.  Empty: a
  /// moving-block bootstrap of the logs (not available for eiv).
  std::function<JointLog(std::uint64_t seed)> simulate;
  /// Called after each Monte Carlo run with (done, total), if given; never
  /// from two threads at once.
  std::function<void(int, int)> progress;
  /// Runs the Monte Carlo fits (and simulations) in parallel, if given
  /// (`identify -j`); `simulate` must then be callable from several threads.
  /// The estimates do not depend on it: run r always uses seed + r.
  ParallelFor parallel_for;
  std::string tool_version;  ///< written into the model file
  /// MAP with the robot file's nominal θ and variances as the prior
  /// (method ml), their precision multiplied by this weight; 0: no prior.
  /// Parameters with no nominal variance have no prior.
  double prior_weight = 0.0;
  /// Spatial arms: refit the standard parameters with every link a
  /// physically consistent rigid body (physical.hpp), the robot file's
  /// nominal values as a prior with precision × physical_prior_weight
  /// (0: no prior).  θ is then P π*; the covariance stays the estimator's.
  bool physical = false;
  double physical_prior_weight = 1.0;
};

/// The robot file's nominal θ and variances for `names` (the identification's
/// parameters, with `extras`): a spatial arm's nominal base parameters for
/// those extras, a planar arm's by name; a parameter the file does not give
/// has variance 0 (no prior).
void nominal_prior(const RobotDescription& robot, const RegressorExtras& extras,
                   const std::vector<std::string>& names, Eigen::VectorXd& mean,
                   Eigen::VectorXd& variance);

/// One candidate model structure of `--extras auto`.
struct ExtrasCandidate {
  RegressorExtras extras;
  int parameters = 0;         ///< columns of θ
  bool identifiable = false;  ///< false: Φ rank deficient on these logs (not scored)
  double bic = 0;             ///< m_eff·Σ_i log σ̂_i² + p·log(m_eff·n); lower is better
  int correlation_lag = 0;    ///< of its residual (samples)
  Eigen::VectorXd residual_variance;  ///< σ̂_i² per joint (N²m²)
  std::string note;                   ///< why not identifiable
};

/// The choice of `--extras auto`: the identifiable candidate of least BIC.
struct ExtrasSelection {
  std::vector<ExtrasCandidate> candidates;  ///< none, then c, a, o, ca, co, ao, cao
  int chosen = -1;                          ///< index into candidates
  double effective_samples = 0;  ///< m_eff = m / lag of the richest identifiable candidate
  std::string reason;            ///< one sentence for people
};

/// What the fit leaves unexplained, per joint: the correlation of the
/// torque residual τ_i − Φ_iθ̂ with sign(q̇_i) (an unmodelled Coulomb
/// friction) and with q̈_i (a missing inertia, an armature), over the fitted
/// samples.  |r| near 1 says the term is missing; near 0 that it is not.
struct ResidualDiagnostic {
  Eigen::VectorXd sign_velocity;  ///< corr(r_i, sign q̇_i)
  Eigen::VectorXd acceleration;   ///< corr(r_i, q̈_i)
};
ResidualDiagnostic residual_diagnostic(const Regression& reg, const Eigen::VectorXd& theta,
                                       const std::vector<PreprocessedLog>& logs);

/// "none", or the enabled extras joined by commas ("coulomb,offset").
std::string extras_name(const RegressorExtras& e);

/// Scores every combination of the extras on the preprocessed logs by BIC
/// with the estimator of `options` (its prior, if any, per candidate).
/// Documented in docs/identification.md ("Model structure").
ExtrasSelection select_extras(const RobotDescription& robot,
                              const std::vector<PreprocessedLog>& logs,
                              const IdentifyOptions& options);

struct IdentifySummary {
  ModelFile model;                           ///< everything a model.yaml holds
  std::optional<ExtrasSelection> selection;  ///< with select_extras
  ResidualDiagnostic residuals;              ///< of the fit
  Estimate estimate;  ///< the estimator's own output (covariances, diagnostics)
  /// With `physical`: the constrained fit (estimate.theta is its β) and the
  /// unconstrained estimate it replaced.
  std::optional<PhysicalFit> physical;
  Eigen::VectorXd unconstrained_theta;
  Eigen::MatrixXd runs;  ///< Monte Carlo: one θ per column (empty without)
  int logs = 0;          ///< fitted logs
};

/// Identifies θ of `robot` from fault-free logs and scores it on held-out
/// ones.  Throws InputError for bad input (rank-deficient excitation, a
/// missing EIV noise level, a log too short for the filter, ...).
/// The robot file's sensors set the defaults a real log needs: measured
/// torques are sampled (no half-sample re-centring), measured dq is used
/// instead of differentiating q.
inline void apply_sensor_defaults(const RobotDescription& r, PreprocessOptions& pre) {
  if (r.measured_torque) pre.torque_held = false;
  if (r.measured_velocity) pre.use_logged_velocity = true;
}

IdentifySummary identify(const RobotDescription& robot, const std::vector<LogInput>& logs,
                         const std::vector<LogInput>& validation, const IdentifyOptions& options);

/// A model's inverse dynamics along a log's motion, after the same
/// preprocessing as identification.
struct Prediction {
  Eigen::VectorXd t;
  Eigen::MatrixXd tau;                ///< the log's torques after preprocessing (samples × joints)
  Eigen::MatrixXd tau_pred;           ///< Φ θ (samples × joints)
  Validation validation;              ///< errors of tau_pred against tau
  std::vector<std::string> warnings;  ///< e.g. a log rate unlike the robot file's (check_log_rate)
  [[nodiscard]] long samples() const { return t.size(); }
};

/// `options.cutoff_hz` ≤ 0 takes the model's; `options.decimate` ≤ 0 keeps every sample.
Prediction predict(const ModelFile& model, const JointLog& log, PreprocessOptions options);

}  // namespace hosmo
