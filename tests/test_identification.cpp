/// @file
/// Identification: Butterworth and filtfilt against their defining
/// properties, preprocessing derivatives on known signals, estimators on
/// data with a known answer (covariance calibration by Monte Carlo), and the
/// COMAU arm recovered from a fresh simulated excitation.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "eigen_matchers.hpp"
#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/random.hpp"
#include "hosmo/ident/estimate.hpp"
#include "hosmo/ident/excitation.hpp"
#include "hosmo/ident/filter.hpp"
#include "hosmo/ident/identify.hpp"
#include "hosmo/ident/preprocess.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"
#include "scratch.hpp"

namespace {

using namespace hosmo;

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

TEST(Butterworth, UnitDcGainAndHalfPowerAtCutoff) {
  for (int order = 1; order <= 8; ++order) {
    const auto sos = butterworth_lowpass(order, 12.5, 1000.0);
    EXPECT_NEAR(std::abs(frequency_response(sos, 0.0, 1000.0)), 1.0, 1e-12) << order;
    EXPECT_NEAR(std::abs(frequency_response(sos, 12.5, 1000.0)), 1.0 / std::sqrt(2.0), 1e-9)
        << order;
    // Monotone roll-off: an octave above the cut-off the gain is 1/sqrt(1 + 2^(2N))
    // up to the bilinear warping (small at fc ≪ fs).
    const double g = std::abs(frequency_response(sos, 25.0, 1000.0));
    EXPECT_NEAR(g, 1.0 / std::sqrt(1.0 + std::pow(2.0, 2 * order)), 0.02) << order;
    for (const auto& s : sos) {  // poles inside the unit circle
      const double disc = s.a[1] * s.a[1] - 4 * s.a[2];
      if (disc < 0)
        EXPECT_LT(s.a[2], 1.0);
      else
        EXPECT_LT(std::abs(s.a[1]) / 2 + std::sqrt(disc) / 2, 1.0);
    }
  }
  EXPECT_THROW(butterworth_lowpass(4, 600.0, 1000.0), std::invalid_argument);
  EXPECT_EQ(filtfilt_padding(butterworth_lowpass(4, 10, 1000)), 15);
  EXPECT_EQ(filtfilt_padding(butterworth_lowpass(5, 10, 1000)), 18);
}

TEST(Filtfilt, IsZeroPhaseWithSquaredMagnitude) {
  const double fs = 1000, fc = 20, f = 15;
  const auto sos = butterworth_lowpass(4, fc, fs);
  std::vector<double> x(5000);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::sin(2 * M_PI * f * k / fs);
  const auto y = filtfilt(sos, x);
  const double gain = std::norm(frequency_response(sos, f, fs));  // |H|²
  for (std::size_t k = 1000; k < 4000; ++k) EXPECT_NEAR(y[k], gain * x[k], 1e-6);
  // A constant passes unchanged, edges included (steady-state initial conditions).
  const auto c = filtfilt(sos, std::vector<double>(200, 3.25));
  for (double v : c) EXPECT_NEAR(v, 3.25, 1e-9);
  EXPECT_THROW(filtfilt(sos, std::vector<double>(15, 1.0)), std::invalid_argument);
}

TEST(Preprocess, DerivativesOfAKnownMotionAndResampling) {
  RobotDescription robot = load_robot(config("configs/robots/comau_smart3.yaml"));
  JointLog log;
  log.source = "synthetic";
  const long m = 6000;
  std::mt19937 g(3);
  std::uniform_real_distribution<double> jitter(-0.3e-3, 0.3e-3);
  log.t.resize(m);
  log.q.resize(3, m);
  log.tau.resize(3, m);
  for (long k = 0; k < m; ++k) {
    log.t(k) = k * 1e-3 + (k > 0 && k < m - 1 ? jitter(g) : 0.0);  // irregular
    for (int i = 0; i < 3; ++i) {
      const double w = 2 * M_PI * (0.3 + 0.2 * i);
      log.q(i, k) = std::sin(w * log.t(k));
      log.tau(i, k) = std::cos(w * log.t(k));
    }
  }
  PreprocessOptions o;
  const PreprocessedLog p = preprocess(log, o);
  EXPECT_TRUE(p.resampled);
  EXPECT_EQ(p.cutoff_hz, 5.0);
  EXPECT_NEAR(p.decimate, 20, 1);  // rate ≈ 10 × cut-off
  for (long k = 0; k < p.samples(); ++k)
    for (int i = 0; i < 3; ++i) {
      const double w = 2 * M_PI * (0.3 + 0.2 * i), t = p.t(k);
      EXPECT_NEAR(p.q(i, k), std::sin(w * t), 2e-3);
      EXPECT_NEAR(p.dq(i, k), w * std::cos(w * t), 2e-2);
      EXPECT_NEAR(p.ddq(i, k), -w * w * std::sin(w * t), 0.1);
    }
  o.cutoff_hz = 700;
  try {
    (void)preprocess(log, o);
    ADD_FAILURE() << "cut-off above Nyquist accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not below Nyquist"), std::string::npos) << e.what();
  }
}

// A log's stamps against the robot file's sample_time: a factor of 50 or
// more either way is a unit error (ms or sample numbers for s), refused with
// the log, its first sample's line and the column; 25 % or more is a warning.
TEST(Preprocess, LogRateUnlikeTheRobotFilesIsAWarningOrAUnitError) {
  JointLog log;
  log.source = "r.csv";
  log.first_line = 7;
  auto stamped = [&](double step) {
    log.t = Eigen::VectorXd::LinSpaced(101, 0.0, 100 * step);
    return log;
  };
  EXPECT_EQ(check_log_rate(stamped(1e-3), 1e-3), "");
  EXPECT_EQ(check_log_rate(stamped(1.2e-3), 1e-3), "");  // within 25 %
  EXPECT_EQ(check_log_rate(stamped(1e-3), 0.0), "");     // no sample_time: not checked
  const std::string w = check_log_rate(stamped(2e-3), 1e-3);
  EXPECT_NE(w.find("r.csv"), std::string::npos) << w;
  EXPECT_NE(w.find("2 ms"), std::string::npos) << w;
  EXPECT_NE(w.find("2 × the robot file's sample_time 1 ms"), std::string::npos) << w;
  EXPECT_NE(check_log_rate(stamped(0.7e-3), 1e-3), "");
  EXPECT_NE(check_log_rate(stamped(40e-3), 1e-3), "");  // 40×: slow, but possible
  for (const double step : {1.0, 1e-3 * 51, 1e-3 / 51, 1e-9}) {
    try {
      (void)check_log_rate(stamped(step), 1e-3);
      ADD_FAILURE() << "step " << step << " accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("r.csv:7: field 't'"), std::string::npos) << m;
      EXPECT_NE(m.find("time_scale"), std::string::npos) << m;
    }
  }
  // The median, not the mean: lost samples do not move it.
  log.t = Eigen::VectorXd::LinSpaced(101, 0.0, 0.1);
  log.t.tail(10).array() += 5.0;
  EXPECT_EQ(check_log_rate(log, 1e-3), "");
}

// Angles far outside the position limits (10 % of the range) are a warning
// that names the joint and the likely mistake; within them, none.
TEST(Preprocess, AnglesFarOutsideThePositionLimitsAreAWarning) {
  JointLog log;
  log.source = "deg.csv";
  log.t = Eigen::VectorXd::LinSpaced(50, 0.0, 0.049);
  log.q = Eigen::MatrixXd::Zero(3, 50);
  log.q.row(0) = Eigen::RowVectorXd::LinSpaced(50, -1.0, 1.0);
  log.q.row(1) = Eigen::RowVectorXd::LinSpaced(50, -57.3, 57.3);  // ±1 rad in degrees
  log.q.row(2) = Eigen::RowVectorXd::LinSpaced(50, 0.0, 2.25);    // 0.25 over a range of 3: within
  const Eigen::Vector3d lo(-2.0, -2.0, -1.0), hi(2.0, 2.0, 2.0);
  const auto w = check_log_positions(log, lo, hi);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("deg.csv: q2 spans [-57.3, 57.3] against its position limits [-2, 2]"),
            std::string::npos)
      << w[0];
  EXPECT_NE(w[0].find("degrees"), std::string::npos) << w[0];
  log.q(2, 49) = 2.31;  // 0.31 over a range of 3: beyond 10 %
  EXPECT_EQ(check_log_positions(log, lo, hi).size(), 2u);
  const Eigen::Vector3d inf = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  EXPECT_TRUE(check_log_positions(log, -inf, inf).empty());  // no limits: not checked
}

/// A linear regression with a known θ and per-joint noise, laid out as the
/// identification stacks it (3 joints, rows k·3 + i).
Regression synthetic_regression(std::mt19937& g, const Eigen::VectorXd& theta, long m,
                                const Eigen::Vector3d& sigma) {
  Regression r;
  r.joints = 3;
  r.A.resize(3 * m, theta.size());
  r.y.resize(3 * m);
  r.log_start = {0};
  std::normal_distribution<double> N01(0.0, 1.0);
  for (long k = 0; k < 3 * m; ++k) {
    for (long j = 0; j < theta.size(); ++j) r.A(k, j) = N01(g) * (1.0 + j);
    r.y(k) = r.A.row(k).dot(theta) + sigma(k % 3) * N01(g);
  }
  return r;
}

TEST(Estimate, EveryMethodIsUnbiasedAndItsCovarianceCalibrated) {
  const Eigen::VectorXd theta = (Eigen::VectorXd(5) << 1.0, -2.0, 0.5, 3.0, 0.01).finished();
  const Eigen::Vector3d sigma(0.5, 2.0, 5.0);  // very different joints: WLS/ML should gain
  const std::vector<std::string> names = {"a", "b", "c", "d", "e"};
  for (Method method : {Method::ols, Method::wls, Method::ml}) {
    std::mt19937 g(11);
    EstimateOptions o;
    o.method = method;
    o.correlation_lag = 0;  // white residuals
    const int runs = 200;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(5), var = Eigen::VectorXd::Zero(5),
                    reported = mean;
    Eigen::Vector3d noise = Eigen::Vector3d::Zero();
    for (int r = 0; r < runs; ++r) {
      const Estimate e = estimate(synthetic_regression(g, theta, 300, sigma), names, o);
      mean += e.theta / runs;
      var += (e.theta - theta).array().square().matrix() / runs;
      reported += e.covariance.diagonal() / runs;
      noise += e.noise_variance / runs;
    }
    // WLS and ML estimate each joint's noise variance (OLS pools them).
    if (method != Method::ols) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(noise(i) / (sigma(i) * sigma(i)), 1.0, 0.03)
            << method_name(method) << " joint " << i;
      }
    }
    // Mean within 4 standard errors; empirical variance within 25% of the reported.
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(mean(j), theta(j), 4 * std::sqrt(var(j) / runs))
          << method_name(method) << " θ" << j;
      EXPECT_NEAR(var(j) / reported(j), 1.0, 0.25) << method_name(method) << " θ" << j;
    }
  }
}

TEST(Estimate, WeightingBeatsOrdinaryLeastSquaresWhenJointsDifferInNoise) {
  const Eigen::VectorXd theta = (Eigen::VectorXd(3) << 1.0, -2.0, 0.5).finished();
  std::mt19937 g(5);
  const Regression r = synthetic_regression(g, theta, 2000, Eigen::Vector3d(0.1, 1.0, 10.0));
  EstimateOptions o;
  o.method = Method::ols;
  const double ols = estimate(r, {"a", "b", "c"}, o).covariance.trace();
  o.method = Method::ml;
  const double ml = estimate(r, {"a", "b", "c"}, o).covariance.trace();
  EXPECT_LT(ml, 0.2 * ols);
}

TEST(Estimate, RankDeficiencyNamesTheParameters) {
  Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  sc.duration = 8;
  const SimulationResult r = simulate(sc);
  JointLog log;
  log.source = "still.csv";
  log.t = r.t, log.q = r.q, log.tau = r.tau;
  log.q.row(2).setConstant(0.5);  // joint 3 locked: its friction cannot show
  const Regression reg = build_regression(sc.robot, {true, false, false}, {preprocess(log, {})});
  try {
    (void)estimate(reg, parameter_names(3, {true, false, false}), {});
    ADD_FAILURE() << "rank deficiency not detected";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("rank deficient"), std::string::npos) << m;
    EXPECT_NE(m.find("fc3"), std::string::npos) << m;  // joint 3 never reverses: no Coulomb
    EXPECT_NE(m.find("reverse joint 3"), std::string::npos) << m;
  }
}

// ML's white-noise covariance is (AᵀWA + Λ)⁻¹ with W the final per-joint
// weights 1/σ̂_i² and Λ the prior's inverse variances: checked against the
// normal equations solved here (a second derivation), over more rows than
// one 3000-row block of the QR, with and without a prior on two parameters.
TEST(Estimate, MlWhiteCovarianceIsTheInverseOfTheWeightedNormalEquations) {
  const Eigen::VectorXd theta = (Eigen::VectorXd(5) << 1.0, -2.0, 0.5, 3.0, 0.01).finished();
  std::mt19937 g(3);
  const Regression r = synthetic_regression(g, theta, 2500, Eigen::Vector3d(0.5, 2.0, 5.0));
  for (const bool prior : {false, true}) {
    EstimateOptions o;
    o.method = Method::ml;
    if (prior) {
      o.prior_mean = theta;
      o.prior_variance = (Eigen::VectorXd(5) << 1e-4, 0, 0, 2e-5, 0).finished();
    }
    const Estimate e = estimate(r, {"a", "b", "c", "d", "e"}, o);
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(5, 5);
    for (long k = 0; k < r.y.size(); ++k)
      N += r.A.row(k).transpose() * r.A.row(k) / e.noise_variance(k % 3);
    if (prior)
      for (long j = 0; j < 5; ++j)
        if (o.prior_variance(j) > 0) N(j, j) += 1.0 / o.prior_variance(j);
    const Eigen::MatrixXd want = N.inverse();
    EXPECT_LT((e.covariance_white - want).cwiseAbs().maxCoeff(), 1e-9 * want.cwiseAbs().maxCoeff())
        << (prior ? "with" : "without") << " a prior";
  }
}

TEST(Estimate, TooFewSamplesIsAnError) {
  std::mt19937 g(1);
  const Regression r =
      synthetic_regression(g, Eigen::VectorXd::Ones(9), 5, Eigen::Vector3d::Ones());
  EXPECT_THROW((void)estimate(r, std::vector<std::string>(9, "x"), {}), InputError);
}

/// A fresh excitation of the COMAU arm: another trajectory and seed than the
/// bundled datasets, true parameters away from Table II, the paper's input noise.
Scenario fresh_excitation(std::uint64_t seed, Eigen::VectorXd& truth, bool coulomb) {
  Scenario sc = load_scenario(config("configs/scenarios/excitation.yaml"));
  sc.seed = seed;
  sc.duration = 60;
  sc.plant = PlantSpec{};
  sc.plant.coulomb = Eigen::Vector3d::Zero();
  sc.plant.initial_offset = Eigen::Vector3d::Zero();
  Eigen::VectorXd scale(9);
  scale << 1.3, 0.85, 1.1, 0.9, 1.2, 1.25, 0.8, 1.15, 0.9;
  sc.robot.parameters = sc.robot.parameters.cwiseProduct(scale);  // exact model class, new θ
  truth = sc.robot.parameters;
  if (coulomb) {
    sc.plant.coulomb = Eigen::Vector3d(25.0, 8.0, 2.0);
    truth.conservativeResize(12);
    truth.tail(3) = sc.plant.coulomb;
  }
  sc.trajectory.base_frequency = 0.08;
  sc.trajectory.q0 << -0.2, 0.4, -0.3;
  sc.trajectory.a << 0.25, 0.20, -0.15, 0.12, 0.10, 0.35, -0.30, 0.20, 0.15, -0.12, -0.40, 0.45,
      0.40, -0.35, 0.30;
  sc.trajectory.b << -0.20, 0.15, 0.10, -0.08, 0.06, 0.30, 0.20, -0.20, 0.12, 0.10, 0.50, -0.35,
      0.30, 0.25, -0.25;
  sc.sensors.torque_noise_variance = 1.0;
  sc.sensors.torque_noise_site = SensorSpec::NoiseSite::input;
  return sc;
}

Estimate identify_simulated(const Scenario& sc, const RegressorExtras& extras) {
  const SimulationResult r = simulate(sc);
  JointLog log;
  log.source = "fresh.csv";
  log.t = r.t, log.q = r.q, log.tau = r.tau;  // positions and torques only, as a robot logs
  const Regression reg = build_regression(sc.robot, extras, {preprocess(log, {})});
  return estimate(reg, parameter_names(3, extras), {});
}

TEST(Identification, RecoversAFreshComauExcitationWithCalibratedCovariance) {
  Eigen::VectorXd truth;
  const Scenario sc = fresh_excitation(777, truth, false);
  const Estimate e = identify_simulated(sc, {});
  int within3 = 0;
  for (int i = 0; i < 9; ++i) {
    const double rel = std::abs(e.theta(i) - truth(i)) / truth(i);
    EXPECT_LT(rel, i == 0 ? 0.03 : 0.01)
        << "gamma" << i + 1 << ": " << e.theta(i) << " vs " << truth(i);
    const double z = (e.theta(i) - truth(i)) / std::sqrt(e.covariance(i, i));
    within3 += std::abs(z) < 3;
  }
  EXPECT_GE(within3, 8);
}

TEST(Identification, RecoversViscousAndCoulombFriction) {
  Eigen::VectorXd truth;
  const Scenario sc = fresh_excitation(778, truth, true);
  const Estimate e = identify_simulated(sc, {true, false, false});
  for (int i = 6; i < 12; ++i)
    EXPECT_LT(std::abs(e.theta(i) - truth(i)) / truth(i), 0.03)
        << i << ": " << e.theta(i) << " vs " << truth(i);
}

JointLog as_log(const SimulationResult& r, const std::string& source) {
  JointLog log;
  log.source = source;
  log.t = r.t, log.q = r.q, log.tau = r.tau;
  return log;
}

// --extras auto on data with a known answer: BIC picks Coulomb friction where
// the plant has it (and recovers it), and nothing where it has none; the
// residual diagnostic shows the missing term only when it is missing.
TEST(ModelStructure, BicChoosesCoulombExactlyWhereThePlantHasIt) {
  const RegressorExtras none{}, coulomb{true, false, false};
  for (const std::uint64_t seed : {4101u, 4102u})
    for (const bool has_coulomb : {false, true}) {
      Eigen::VectorXd truth;
      Scenario sc = fresh_excitation(seed, truth, has_coulomb);
      sc.duration = 30;
      const JointLog log = as_log(simulate(sc), "fresh.csv");
      IdentifyOptions o;
      o.select_extras = true;
      const IdentifySummary s = identify(sc.robot, {{log, "fresh.csv", "x"}}, {}, o);
      ASSERT_TRUE(s.selection.has_value());
      const ExtrasSelection& sel = *s.selection;
      ASSERT_EQ(sel.candidates.size(), 8u);
      EXPECT_EQ(extras_name(sel.candidates.front().extras), "none");
      const ExtrasCandidate& chosen = sel.candidates[static_cast<std::size_t>(sel.chosen)];
      EXPECT_TRUE(chosen.extras == (has_coulomb ? coulomb : none))
          << "seed " << seed << ", plant " << (has_coulomb ? "with" : "without")
          << " Coulomb: chose " << extras_name(chosen.extras) << "; " << sel.reason;
      for (const ExtrasCandidate& c : sel.candidates)  // the choice is the least BIC
        if (c.identifiable) {
          EXPECT_GE(c.bic, chosen.bic);
        }
      EXPECT_TRUE(s.model.extras == chosen.extras);
      EXPECT_GT(sel.effective_samples, 0);
      EXPECT_LT(sel.effective_samples, static_cast<double>(s.model.samples));
      if (has_coulomb) {
        ASSERT_EQ(s.model.values.size(), 12);
        for (int i = 9; i < 12; ++i)
          EXPECT_LT(std::abs(s.model.values(i) - truth(i)) / truth(i), 0.05) << s.model.names[i];
      }
      // The fit with every term has no residual left that follows sign(q̇).
      EXPECT_LT(s.residuals.sign_velocity.cwiseAbs().maxCoeff(), 0.1)
          << s.residuals.sign_velocity.transpose();
      if (has_coulomb) {
        // Without the Coulomb columns, joint 1's residual is its friction.
        IdentifyOptions plain;
        const IdentifySummary p = identify(sc.robot, {{log, "fresh.csv", "x"}}, {}, plain);
        EXPECT_GT(std::abs(p.residuals.sign_velocity(0)), 0.3)
            << p.residuals.sign_velocity.transpose();
      }
    }
  IdentifyOptions eiv;
  eiv.select_extras = true;
  eiv.method = Method::eiv;
  Eigen::VectorXd truth;
  const Scenario sc = fresh_excitation(4101, truth, false);
  EXPECT_THROW((void)select_extras(sc.robot, {}, eiv), InputError);
}

// The pipeline as a library call, without the binary: known truth, provenance
// carried through, and a Monte Carlo whose spread matches the covariance.
TEST(IdentifyPipeline, LibraryCallRecoversTheTruthWithProvenanceAndMonteCarlo) {
  Eigen::VectorXd truth;
  Scenario sc = fresh_excitation(901, truth, false);
  sc.duration = 30;
  const JointLog fit = as_log(simulate(sc), "fit.csv");
  Scenario other = sc;
  other.seed = 902;
  const JointLog held = as_log(simulate(other), "held.csv");
  IdentifyOptions o;
  o.monte_carlo = 12;
  o.seed = 5000;
  int calls = 0;
  o.simulate = [&](std::uint64_t seed) {
    Scenario s = sc;
    s.seed = seed;
    return as_log(simulate(s), "mc.csv");
  };
  o.progress = [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 12);
    EXPECT_EQ(done, calls);
  };
  const IdentifySummary s =
      identify(sc.robot, {{fit, "fit.csv", "abc"}}, {{held, "held.csv", "def"}}, o);
  const ModelFile& m = s.model;
  ASSERT_EQ(m.values.size(), 9);
  for (int i = 0; i < 9; ++i)
    EXPECT_LT(std::abs(m.values(i) - truth(i)) / truth(i), i == 0 ? 0.05 : 0.02) << m.names[i];
  ASSERT_EQ(m.inputs.size(), 1u);
  EXPECT_EQ(m.inputs[0].path, "fit.csv");
  EXPECT_EQ(m.inputs[0].sha256, "abc");
  ASSERT_EQ(m.validation.size(), 1u);
  EXPECT_EQ(m.validation[0].file.sha256, "def");
  EXPECT_LT(m.validation[0].relative_error_total, 0.05);
  EXPECT_EQ(m.method, "ml");
  EXPECT_EQ(m.monte_carlo_kind, "simulation");
  EXPECT_EQ(calls, 12);
  ASSERT_EQ(s.runs.cols(), 12);
  // Var over 12 runs has 11 degrees of freedom: its ratio to the predicted
  // variance lies in [0.25, 2.4] with 99 % probability per parameter.
  int agree = 0;
  for (int i = 0; i < 9; ++i) {
    const double ratio = m.monte_carlo_variance(i) / m.covariance(i, i);
    agree += ratio > 0.25 && ratio < 2.4;
    EXPECT_LT(std::abs(m.monte_carlo_mean(i) - truth(i)),
              4 * std::sqrt(m.covariance(i, i) / 12 + m.covariance(i, i)))
        << m.names[i];
  }
  EXPECT_GE(agree, 8);
  // The same call with the same seed gives the same bytes of θ.
  IdentifyOptions once = o;
  once.progress = {};
  EXPECT_EQ(identify(sc.robot, {{fit, "fit.csv", "abc"}}, {}, once).model.monte_carlo_mean,
            m.monte_carlo_mean);
}

// MAP with the robot file's prior: a log in which joint 3 never moves leaves
// its viscous friction γ9 unexcited.  Without a prior that is a rank
// deficiency naming γ9; with one, γ9 stays at its prior mean with the
// prior's variance, the excited parameters are recovered, and the model file
// says which parameter the prior held.
TEST(IdentifyPipeline, APriorHoldsWhatTheLogDoesNotExcite) {
  Eigen::VectorXd truth;
  Scenario sc = fresh_excitation(905, truth, false);
  sc.duration = 30;
  sc.trajectory.a.row(2).setZero();
  sc.trajectory.b.row(2).setZero();
  JointLog log = as_log(simulate(sc), "still3.csv");
  log.q.row(2).setConstant(log.q(2, 0));  // a locked joint: exactly still in the log
  IdentifyOptions o;
  try {
    (void)identify(sc.robot, {{log, "still3.csv", "x"}}, {}, o);
    ADD_FAILURE() << "joint 3 never moves: its viscous friction is not identifiable";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gamma9"), std::string::npos) << e.what();
  }
  RobotDescription prior = sc.robot;
  prior.parameters = truth.cwiseProduct(Eigen::VectorXd::Constant(9, 1.05));  // 5 % off
  prior.variances = (0.1 * truth).cwiseAbs2();
  o.prior_weight = 1.0;
  const IdentifySummary s = identify(prior, {{log, "still3.csv", "x"}}, {}, o);
  const ModelFile& m = s.model;
  EXPECT_EQ(m.method, "map");
  ASSERT_EQ(m.values.size(), 9);
  EXPECT_NEAR(m.values(8), prior.parameters(8), 1e-9 * std::abs(prior.parameters(8)));
  EXPECT_NEAR(m.covariance(8, 8), prior.variances(8), 0.01 * prior.variances(8));
  for (int i = 0; i < 8; ++i)
    EXPECT_LT(std::abs(m.values(i) - truth(i)), 4 * std::sqrt(m.covariance(i, i)) + 0.01 * truth(i))
        << m.names[static_cast<std::size_t>(i)];
  bool said = false;
  for (const auto& w : m.warnings)
    said = said || w.find("held by the robot file's prior: gamma9") != std::string::npos;
  EXPECT_TRUE(said);
  // The prior needs variances; none is an error that says so.
  prior.variances.setZero();
  EXPECT_THROW((void)identify(prior, {{log, "still3.csv", "x"}}, {}, o), InputError);
  // and it needs ML.
  prior.variances = (0.1 * truth).cwiseAbs2();
  o.method = Method::ols;
  EXPECT_THROW((void)identify(prior, {{log, "still3.csv", "x"}}, {}, o), InputError);
}

TEST(IdentifyPipeline, PredictWithTheTrueParametersReproducesTheTorques) {
  Eigen::VectorXd truth;
  Scenario sc = fresh_excitation(903, truth, false);
  sc.duration = 20;
  sc.sensors.torque_noise_variance = 0;
  ModelFile m;
  m.robot = sc.robot;
  m.names = parameter_names(3, {});
  m.values = truth;
  m.covariance = Eigen::MatrixXd::Zero(9, 9);
  m.cutoff_hz = 5;
  const Prediction p = predict(m, as_log(simulate(sc), "x.csv"), {});
  ASSERT_GT(p.samples(), 1000);
  EXPECT_EQ(p.tau.cols(), 3);
  EXPECT_LT(p.validation.relative_error_total, 0.01);
  // A wrong model predicts worse: the check can fail.
  m.values *= 1.1;
  EXPECT_GT(predict(m, as_log(simulate(sc), "x.csv"), {}).validation.relative_error_total, 0.05);
}

}  // namespace

namespace {

/// A designed excitation `t` is at rest at the start and end of its period,
/// and within `o`'s position range (about t.q0), velocity and acceleration
/// limits times `tolerance` on a grid of 2000 points over its 10 s period
/// (10x finer than the design's 200).
void expect_at_rest_and_within_limits(const TrajectorySpec& t, const ExcitationOptions& o,
                                      double tolerance) {
  const int n = static_cast<int>(t.a.rows());
  Eigen::VectorXd q, dq, ddq;
  for (double time : {0.0, 1.0 / o.base_frequency}) {
    evaluate_reference(t, n, time, q, dq, ddq);
    EXPECT_LT(dq.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(ddq.cwiseAbs().maxCoeff(), 1e-12);
  }
  for (int k = 0; k < 2000; ++k) {
    evaluate_reference(t, n, k * 0.005, q, dq, ddq);
    for (int i = 0; i < n; ++i) {
      EXPECT_LE(std::abs(q(i) - t.q0(i)), o.position_range(i) * tolerance);
      EXPECT_LE(std::abs(dq(i)), o.velocity_limit(i) * tolerance);
      EXPECT_LE(std::abs(ddq(i)), o.acceleration_limit(i) * tolerance);
    }
  }
}

TEST(Excitation, BeatsTheBundledTrajectoryWithinLimitsAndStartsAtRest) {
  const RobotDescription robot = load_robot(config("configs/robots/comau_smart3.yaml"));
  ExcitationOptions o;
  o.position_range = Eigen::Vector3d(1.2, 1.0, 1.5);
  o.velocity_limit = Eigen::Vector3d(1.0, 1.0, 2.0);
  o.acceleration_limit = Eigen::Vector3d(3.0, 3.0, 6.0);
  o.max_evaluations = 1500;
  const ExcitationResult r = design_excitation(robot, o);
  EXPECT_LT(r.max_violation, 1e-3);
  const Scenario bundled = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  const double bundled_cond = evaluate_excitation(robot, bundled.trajectory, o).condition_number;
  EXPECT_LT(r.condition_number, bundled_cond);
  // At rest at both ends; the limits hold on a finer grid than the optimiser used.
  expect_at_rest_and_within_limits(r.trajectory, o, 1.01);
  // Same seed, same design.
  const ExcitationResult again = design_excitation(robot, o);
  EXPECT_TRUE((again.trajectory.a.array() == r.trajectory.a.array()).all());
}

// A spatial arm's 48 free coefficients: the search scales each candidate
// into the kinematic limits, so it moves over the motion's shape.  Its
// constrained predecessor (ISRES, then COBYLA) stayed near its start here
// (cond 130.7 after 1500 evaluations of the UR5e scenario's command).  The
// bundled UR5e excitation is that command's design (1500 evaluations,
// cond 14.5): 600 evaluations come within 20 % of it.
TEST(Excitation, ASpatialArmsDesignBeatsTheBundledOneWithinEveryLimit) {
  const RobotDescription robot = load_robot(config("configs/robots/ur5e.yaml"));
  ExcitationOptions o;  // the options of configs/scenarios/ur5e_excitation.yaml's header
  o.q0 = (Eigen::VectorXd(6) << 0, -1.57, 1.4, -1.4, -1.57, 0).finished();
  o.position_range = (Eigen::VectorXd(6) << 1, 0.6, 0.8, 1, 1, 1.2).finished();
  o.velocity_limit = (Eigen::VectorXd(6) << 1.5, 1.5, 1.5, 2, 2, 2).finished();
  o.acceleration_limit = (Eigen::VectorXd(6) << 5, 5, 5, 8, 8, 8).finished();
  o.extras.coulomb = true;
  o.max_evaluations = 600;
  const ExcitationResult r = design_excitation(robot, o);
  EXPECT_LT(r.max_violation, 0.0);  // every limit, the 90 % torque limit too
  const Scenario bundled = load_scenario(config("configs/scenarios/ur5e_excitation.yaml"));
  const double bundled_cond = evaluate_excitation(robot, bundled.trajectory, o).condition_number;
  EXPECT_LT(r.condition_number, 1.2 * bundled_cond) << bundled_cond;
  // The criterion of the design is that of its trajectory, recomputed.
  EXPECT_EQ(evaluate_excitation(robot, r.trajectory, o).condition_number, r.condition_number);
  // At rest at both ends; the kinematic limits on a grid 10x finer than the search's.
  expect_at_rest_and_within_limits(r.trajectory, o, 1.005);
}

TEST(Excitation, TrajectoryFileDrivesAScenario) {
  const RobotDescription robot = load_robot(config("configs/robots/comau_smart3.yaml"));
  ExcitationOptions o;
  o.max_evaluations = 300;
  const ExcitationResult r = design_excitation(robot, o);
  const auto dir = hosmo::test::scratch_path("excite_test");
  std::filesystem::create_directories(dir);
  save_trajectory((dir / "traj.yaml").string(), r.trajectory, {{"criterion", "condition"}}, {});
  std::ofstream(dir / "sc.yaml") << "format: hosmo-scenario/1\nrobot: "
                                 << config("configs/robots/comau_smart3.yaml")
                                 << "\nduration: 2\ntrajectory: {kind: file, file: traj.yaml}\n"
                                    "controller: {kp: [400, 400, 400], kd: [40, 40, 40]}\n";
  const Scenario sc = load_scenario((dir / "sc.yaml").string());
  EXPECT_MAT_NEAR(sc.trajectory.a, r.trajectory.a, 0.0);
  const SimulationResult sim = simulate(sc);
  EXPECT_EQ(sim.t.size(), 2001);
  std::filesystem::remove_all(dir);
}

}  // namespace

namespace {

TEST(Preprocess, PeriodAveragingEstimatesTheNoiseFromTheSpreadBetweenPeriods) {
  Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  sc.duration = 60;  // 6 periods of 10 s; noise on the logged torque, variance 1
  sc.seed = 4242;
  const SimulationResult r = simulate(sc);
  JointLog log;
  log.source = "periodic.csv";
  log.t = r.t, log.q = r.q, log.tau = r.tau;
  PreprocessOptions o;
  o.period_s = 10.0;
  const PreprocessedLog p = preprocess(log, o);
  EXPECT_EQ(p.periods, 6);
  EXPECT_EQ(p.samples(), 500);  // one period at 50 Hz
  // Joint 3's command barely varies between periods, so its spread is the noise.
  EXPECT_NEAR(p.noise_variance(2), 1.0, 0.05);
  EXPECT_GT(p.noise_variance(0), 1.0);  // joint 1 adds D/A and resolver-driven command jitter
  // The averaged period, weighted by the period noise, still recovers Table II.
  EstimateOptions eo;
  eo.known_noise_variance = p.noise_variance / p.periods;
  const Estimate e = estimate(build_regression(sc.robot, {}, {p}), parameter_names(3, {}), eo);
  for (int i = 0; i < 9; ++i)
    EXPECT_LT(std::abs(e.theta(i) / sc.robot.parameters(i) - 1), i == 0 ? 0.03 : 0.01) << i;
  o.period_s = 10.0005;  // not a whole number of samples
  EXPECT_THROW((void)preprocess(log, o), InputError);
  o.period_s = 40.0;  // fewer than 2 periods
  EXPECT_THROW((void)preprocess(log, o), InputError);
}

}  // namespace

namespace {

TEST(Preprocess, DerivativeNoiseGainMatchesASimulatedNoiseRecord) {
  const double h = 1e-3;
  const Eigen::Matrix3d G = derivative_noise_gain(4, 5.0, h);
  // Push white noise through the same chain and compare variances.
  RobotDescription robot = load_robot(config("configs/robots/comau_smart3.yaml"));
  JointLog log;
  log.source = "noise";
  const long m = 200000;
  log.t = Eigen::VectorXd::LinSpaced(m, 0.0, (m - 1) * h);
  log.q = Eigen::MatrixXd::Zero(3, m);
  log.tau = Eigen::MatrixXd::Zero(3, m);
  Rng rng(9);
  for (long k = 0; k < m; ++k) log.q(0, k) = rng.normal();
  PreprocessOptions o;
  o.decimate = 1;
  const PreprocessedLog p = preprocess(log, o);
  const double vq = p.q.row(0).squaredNorm() / p.samples(),
               vd = p.dq.row(0).squaredNorm() / p.samples(),
               va = p.ddq.row(0).squaredNorm() / p.samples();
  EXPECT_NEAR(vq / G(0, 0), 1.0, 0.05);
  EXPECT_NEAR(vd / G(1, 1), 1.0, 0.05);
  EXPECT_NEAR(va / G(2, 2), 1.0, 0.05);
  EXPECT_MAT_NEAR(p.derivative_noise_gain, G, 1e-6 * G.norm());
}

TEST(Identification, ErrorsInVariablesRemovesTheBiasOfNoisyPositions) {
  Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  sc.duration = 60;
  sc.seed = 99;
  const SimulationResult r = simulate(sc);
  JointLog log;
  log.source = "noisy_q.csv";
  log.t = r.t, log.q = r.q, log.tau = r.tau;
  // A poor position logger (2 mrad white noise) that the controller never saw.
  Rng rng(17);
  for (long k = 0; k < log.q.cols(); ++k)
    for (int i = 0; i < 3; ++i) log.q(i, k) += 2e-3 * rng.normal();
  PreprocessOptions o;
  o.period_s = 10;
  const PreprocessedLog p = preprocess(log, o);
  // The position noise is estimated from the periods too.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.position_noise_variance(i) / 4e-6, 1.0, 0.1) << i;
  EstimateOptions eo;
  eo.known_noise_variance = p.noise_variance / p.periods;
  const auto names = parameter_names(3, {});
  const Estimate ml = estimate(build_regression(sc.robot, {}, {p}), names, eo);
  const Estimate eiv =
      estimate_errors_in_variables(sc.robot, {}, {p}, names, eo, p.position_noise_variance);
  double ml_err = 0, eiv_err = 0;
  for (int i = 0; i < 9; ++i) {
    ml_err = std::max(ml_err, std::abs(ml.theta(i) / sc.robot.parameters(i) - 1));
    eiv_err = std::max(eiv_err, std::abs(eiv.theta(i) / sc.robot.parameters(i) - 1));
  }
  std::cout << "worst relative error: ml " << ml_err << ", eiv " << eiv_err << "\n";
  EXPECT_LT(eiv_err, 0.5 * ml_err);
  EXPECT_EQ(eiv.method, Method::eiv);
}

}  // namespace

// Eigen plans the blocking of its large products from the cache sizes it
// reads with cpuid, and the blocking orders the sums: the identified model's
// last bits moved between two CI machines (32 KiB and 48 KiB L1).  Every
// hosmo program plans with the same sizes (hosmo/core/eigen_blocking.hpp),
// set before main().  Here: the pin is in effect, and a QR of the size
// identification factors gives other bits under the other machine's sizes,
// the same bits again once pinned.
TEST(Determinism, EigenPlansItsProductsWithHosmosCacheSizes) {
  EXPECT_EQ(Eigen::l1CacheSize(), kEigenL1);
  EXPECT_EQ(Eigen::l2CacheSize(), kEigenL2);
  EXPECT_EQ(Eigen::l3CacheSize(), kEigenL3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(3000, 120);
  for (long j = 0; j < A.cols(); ++j)
    for (long i = 0; i < A.rows(); ++i) A(i, j) = g(rng);
  auto r_factor = [&] {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    return Eigen::MatrixXd(qr.matrixQR().triangularView<Eigen::Upper>());
  };
  const Eigen::MatrixXd pinned = r_factor();
  Eigen::setCpuCacheSizes(48 * 1024, 1024 * 1024, 508 * 1024 * 1024);  // the EPYC VM's
  const Eigen::MatrixXd other = r_factor();
  pin_eigen_blocking();
  const Eigen::MatrixXd again = r_factor();
  EXPECT_TRUE(other.isApprox(pinned, 1e-12));              // the same QR ...
  EXPECT_NE((other - pinned).cwiseAbs().maxCoeff(), 0.0);  // ... in other last bits
  EXPECT_EQ((again - pinned).cwiseAbs().maxCoeff(), 0.0);
}
