/// @file
/// Simulator: energy balance, the paper's regressor recovered from a
/// simulated log by an independently written least-squares fit, sensors,
/// faults and determinism.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <fstream>

#include "eigen_matchers.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"

namespace {

using namespace hosmo;

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

Scenario ideal_scenario(double duration, bool friction) {
  Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  sc.duration = duration;
  sc.sensors.torque_noise_variance = 0.0;
  sc.sensors.quantize_position = sc.sensors.quantize_torque = false;
  if (!friction) sc.robot.parameters.segment(6, 3).setZero();
  return sc;
}

double energy(const PlanarArm<double, 3>& arm, const Eigen::Vector3d& q,
              const Eigen::Vector3d& dq) {
  return arm.kinetic_energy(q, dq) + arm.potential_energy(q);
}

TEST(Simulator, PowerBalanceWithoutFriction) {
  const Scenario sc = ideal_scenario(5.0, false);
  const SimulationResult r = simulate(sc);
  const PlanarArm<double, 3> plant(sc.robot.geometry<3>(), sc.robot.arm_parameters<3>());
  double work = 0.0, scale = 0.0;
  for (long k = 0; k + 1 < r.t.size(); ++k) {
    // Torque is held over the period, so ∫ q̇ᵀτ̄ dt = τ̄_kᵀ (q_{k+1} − q_k) exactly.
    const double dw = r.tau_applied.col(k).dot(r.q_true.col(k + 1) - r.q_true.col(k));
    work += dw;
    scale += std::abs(dw);
  }
  const long K = r.t.size() - 1;
  const double dE =
      energy(plant, r.q_true.col(K), r.dq.col(K)) - energy(plant, r.q_true.col(0), r.dq.col(0));
  EXPECT_NEAR(dE, work, 1e-6 * scale) << "ΔE = " << dE << ", work = " << work;
  EXPECT_GT(scale, 100.0);  // the motion does real work
}

TEST(Simulator, PowerBalanceWithViscousFriction) {
  const Scenario sc = ideal_scenario(5.0, true);
  const SimulationResult r = simulate(sc);
  const PlanarArm<double, 3> plant(sc.robot.geometry<3>(), sc.robot.arm_parameters<3>());
  const Eigen::Vector3d fv = sc.robot.parameters.segment(6, 3);
  double work = 0.0, loss = 0.0;
  const double h = r.sample_time;
  for (long k = 0; k + 1 < r.t.size(); ++k) {
    work += r.tau_applied.col(k).dot(r.q_true.col(k + 1) - r.q_true.col(k));
    const auto p0 = (fv.array() * r.dq.col(k).array().square()).sum();
    const auto p1 = (fv.array() * r.dq.col(k + 1).array().square()).sum();
    loss += 0.5 * h * (p0 + p1);  // trapezoid, O(h²)
  }
  const long K = r.t.size() - 1;
  const double dE =
      energy(plant, r.q_true.col(K), r.dq.col(K)) - energy(plant, r.q_true.col(0), r.dq.col(0));
  EXPECT_GT(loss, 10.0);
  EXPECT_NEAR(dE, work - loss, 1e-4 * loss);
}

// --- An independent Table I regressor: the paper's B(q) (linear in γ), C from
// --- Christoffel symbols of that B by central differences, g written out.
Eigen::Matrix3d paper_B(const Eigen::Vector3d& q, const Eigen::Matrix<double, 9, 1>& y, double l1,
                        double l2) {
  const double c2 = std::cos(q(1)), c3 = std::cos(q(2)), c23 = std::cos(q(1) + q(2));
  Eigen::Matrix3d B;
  B(0, 0) = y(2) + 2 * l1 * y(4) * c2 + 2 * l1 * y(5) * c23 + 2 * l2 * y(5) * c3;
  B(0, 1) = y(1) + l1 * y(4) * c2 + l1 * y(5) * c23 + 2 * l2 * y(5) * c3;
  B(0, 2) = y(0) + l1 * y(5) * c23 + l2 * y(5) * c3;
  B(1, 1) = y(1) + 2 * l2 * y(5) * c3;
  B(1, 2) = y(0) + l2 * y(5) * c3;
  B(2, 2) = y(0);
  B(1, 0) = B(0, 1), B(2, 0) = B(0, 2), B(2, 1) = B(1, 2);
  return B;
}

Eigen::Matrix<double, 3, 9> paper_regressor(const Eigen::Vector3d& q, const Eigen::Vector3d& dq,
                                            const Eigen::Vector3d& ddq, double l1, double l2,
                                            double g0) {
  Eigen::Matrix<double, 3, 9> Phi = Eigen::Matrix<double, 3, 9>::Zero();
  for (int p = 0; p < 6; ++p) {
    Eigen::Matrix<double, 9, 1> e = Eigen::Matrix<double, 9, 1>::Zero();
    e(p) = 1;
    std::array<Eigen::Matrix3d, 3> dB;
    for (int m = 0; m < 3; ++m) {
      Eigen::Vector3d qp = q, qm = q;
      qp(m) += 1e-5, qm(m) -= 1e-5;
      dB[m] = (paper_B(qp, e, l1, l2) - paper_B(qm, e, l1, l2)) / 2e-5;
    }
    Eigen::Vector3d cq = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          cq(i) += 0.5 * (dB[k](i, j) + dB[j](i, k) - dB[i](j, k)) * dq(j) * dq(k);
    Phi.col(p) = paper_B(q, e, l1, l2) * ddq + cq;
  }
  const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1)), c123 = std::cos(q.sum());
  Phi(0, 3) += g0 * c1;
  Phi(0, 4) += g0 * c12, Phi(1, 4) += g0 * c12;
  Phi(0, 5) += g0 * c123, Phi(1, 5) += g0 * c123, Phi(2, 5) += g0 * c123;
  for (int i = 0; i < 3; ++i) Phi(i, 6 + i) = dq(i);
  return Phi;
}

TEST(Simulator, LeastSquaresOnExcitationLogRecoversTableII) {
  const Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  // Through the CSV text, as `hosmo simulate --out` writes it.
  const CsvTable table = parse_csv(
      format_csv(simulation_table(simulate(sc), sc.log, {"format: hosmo-log/1"})), "x.csv");
  auto col = [&](const std::string& n) { return table.values[table.require(n)]; };
  std::array<std::vector<double>, 3> q, dq, ddq, tau;
  for (int i = 0; i < 3; ++i) {
    const std::string s = std::to_string(i + 1);
    q[i] = col("q" + s), dq[i] = col("dq" + s), ddq[i] = col("ddq" + s), tau[i] = col("tau" + s);
  }
  Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> b = Eigen::Matrix<double, 9, 1>::Zero();
  for (std::size_t k = 0; k < table.rows(); ++k) {
    const Eigen::Vector3d Q(q[0][k], q[1][k], q[2][k]), D(dq[0][k], dq[1][k], dq[2][k]),
        DD(ddq[0][k], ddq[1][k], ddq[2][k]), T(tau[0][k], tau[1][k], tau[2][k]);
    const auto Phi = paper_regressor(Q, D, DD, 0.65, 0.6576, 9.81);
    A += Phi.transpose() * Phi;
    b += Phi.transpose() * T;
  }
  const Eigen::Matrix<double, 9, 1> est = A.ldlt().solve(b);
  Eigen::Matrix<double, 9, 1> table2;
  table2 << 0.297, 10.07, 87.91, 57.03, 9.21, 0.316, 66.3, 14.71, 8.29;
  for (int i = 0; i < 9; ++i) {
    const double rel = std::abs(est(i) - table2(i)) / table2(i);
    EXPECT_LT(rel, i == 0 ? 0.10 : 0.02)
        << "gamma" << (i + 1) << ": " << est(i) << " vs " << table2(i);
  }
}

TEST(Simulator, TracksTheReferenceWithinTorqueLimits) {
  const Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  const SimulationResult r = simulate(sc);
  double worst = 0;
  Eigen::VectorXd qr, dqr, ddqr, range_lo = r.q.rowwise().minCoeff(),
                                 range_hi = r.q.rowwise().maxCoeff();
  for (long k = 0; k < r.t.size(); k += 10) {
    evaluate_reference(sc.trajectory, 3, r.t(k), qr, dqr, ddqr);
    worst = std::max(worst, (qr - r.q_true.col(k)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 5e-3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(r.tau.row(i).cwiseAbs().maxCoeff(), sc.robot.torque_limits(i));
    EXPECT_GT(range_hi(i) - range_lo(i), 1.0) << "joint " << i + 1 << " hardly moves";
  }
}

TEST(Simulator, QuantisesPositionAndCommand) {
  const Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  Scenario s2 = sc;
  s2.duration = 0.5;
  s2.sensors.torque_noise_site = SensorSpec::NoiseSite::input;  // the log then holds the D/A output
  const SimulationResult r = simulate(s2);
  for (int i = 0; i < 3; ++i) {
    const double qstep = 2 * M_PI / (65536.0 * sc.robot.reducer_ratios(i));
    const double tstep = 2 * sc.robot.torque_limits(i) / 4096.0;
    for (long k = 0; k < r.t.size(); ++k) {
      EXPECT_NEAR(r.q(i, k) / qstep, std::round(r.q(i, k) / qstep), 1e-6);
      EXPECT_NEAR(r.tau(i, k) / tstep, std::round(r.tau(i, k) / tstep), 1e-9);
      EXPECT_LE(std::abs(r.q(i, k) - r.q_true(i, k)), 0.5 * qstep * (1 + 1e-9));
    }
  }
}

TEST(Simulator, TorqueNoiseHasTheConfiguredVariance) {
  Scenario sc = load_scenario(config("configs/scenarios/excitation_exact.yaml"));
  sc.duration = 20;
  const SimulationResult r = simulate(sc);
  const Eigen::MatrixXd w = r.tau_applied - r.tau - r.fault;
  for (int i = 0; i < 3; ++i) {
    const double var = w.row(i).squaredNorm() / double(w.cols());
    EXPECT_NEAR(var, 1.0, 0.05) << "joint " << i + 1;  // 20001 samples: σ(var) ≈ 0.01
    EXPECT_NEAR(w.row(i).mean(), 0.0, 0.03);
  }
}

TEST(Simulator, FaultShapes) {
  std::vector<FaultSpec> f(6);
  using K = FaultSpec::Kind;
  f[0] = {K::abrupt, 0, 1.0, 2.0, -50.0};
  f[1] = {K::sinusoidal, 1, 1.0, 3.0, 10.0, 0.5, 0.0};
  f[2] = {K::ramp, 2, 1.0, 5.0, 8.0};
  f[2].ramp_time = 2.0;
  f[3] = {K::intermittent, 0, 4.0, 10.0, 5.0};
  f[3].period = 1.0, f[3].duty = 0.25;
  f[4] = {K::loss_of_effectiveness, 1, 4.0, 10.0, 0.3};
  f[5] = {K::stuck, 2, 6.0, 10.0};
  std::vector<double> stuck;
  const Eigen::Vector3d tau(100, 20, 5);
  auto at = [&](double t, const Eigen::Vector3d& tq) { return evaluate_faults(f, t, tq, stuck); };
  EXPECT_MAT_NEAR(at(0.5, tau), Eigen::Vector3d(0, 0, 0), 0.0);
  EXPECT_MAT_NEAR(at(1.5, tau), Eigen::Vector3d(-50, 10 * std::sin(M_PI * 0.5), 8 * 0.25), 1e-12);
  EXPECT_MAT_NEAR(at(3.5, tau), Eigen::Vector3d(0, 0, 8), 1e-12);
  EXPECT_MAT_NEAR(at(4.1, tau), Eigen::Vector3d(5, -0.3 * 20, 8), 1e-12);
  EXPECT_MAT_NEAR(at(4.5, tau), Eigen::Vector3d(0, -6, 8), 1e-12);
  EXPECT_MAT_NEAR(at(6.0, tau), Eigen::Vector3d(5, -6, 0), 1e-12);  // stuck at τ3 = 5
  EXPECT_MAT_NEAR(at(6.5, Eigen::Vector3d(100, 20, 9)), Eigen::Vector3d(0, -6, 5 - 9), 1e-12);
  EXPECT_MAT_NEAR(at(10.0, tau), Eigen::Vector3d(0, 0, 0), 0.0);  // end is exclusive
}

TEST(Simulator, FaultAppearsOnTheAppliedTorque) {
  Scenario sc = load_scenario(config("configs/scenarios/paper_exp.yaml"));
  sc.sensors.torque_noise_variance = 0.0;
  const SimulationResult r = simulate(sc);
  for (long k = 0; k < r.t.size(); ++k) {
    EXPECT_MAT_NEAR(Eigen::VectorXd(r.tau_applied.col(k) - r.tau.col(k)),
                    Eigen::VectorXd(r.fault.col(k)), 1e-12);
    const double t = r.t(k);
    EXPECT_EQ(r.fault(0, k), (t >= 3.0 && t < 5.0) ? -50.0 : 0.0) << t;
    EXPECT_EQ(r.fault(2, k), (t >= 9.0 && t < 11.0) ? -10.0 : 0.0) << t;
  }
}

TEST(Simulator, SlidingModeTermReducesTrackingErrorUnderMismatch) {
  Scenario sc = load_scenario(config("configs/scenarios/excitation.yaml"));
  sc.duration = 10;
  auto worst = [](const Scenario& s) {
    const SimulationResult r = simulate(s);
    Eigen::VectorXd qr, dqr, ddqr;
    double e = 0;
    for (long k = 1000; k < r.t.size(); ++k) {
      evaluate_reference(s.trajectory, 3, r.t(k), qr, dqr, ddqr);
      e = std::max(e, (qr - r.q_true.col(k)).cwiseAbs().maxCoeff());
    }
    return e;
  };
  const double pd = worst(sc);
  sc.controller.sliding_mode = true;
  sc.controller.sm_gain = Eigen::Vector3d::Constant(200.0);
  sc.controller.sm_surface = Eigen::Vector3d::Constant(20.0);
  const double sm = worst(sc);
  EXPECT_LT(sm, 0.7 * pd) << "PD only: " << pd << " rad, with SOSM: " << sm << " rad";
}

// Smooth Coulomb friction is stiff near q̇ = 0: on the KUKA iiwa's light
// wrist (no armature in its URDF) the rate F_c/v_c over the inertia is about
// 3·10⁴/s, past RK4's stability at 4 sub-steps of 0.25 ms.  The simulator
// takes more sub-steps in such periods, and the motion is then the one of
// a run with 25 times the sub-steps, to 1e-9 rad (measured 1.2e-12; with 4
// sub-steps throughout, as before, the two differed by 0.008 rad).  A plant
// without stiff
// friction keeps the scenario's sub-steps (and its bits: the verb digests).
TEST(Simulator, StiffCoulombFrictionGetsTheSubStepsRk4NeedsToStayStable) {
  Scenario sc = load_scenario(config("configs/scenarios/iiwa_excitation.yaml"));
  sc.duration = 1;
  ASSERT_EQ(sc.substeps, 4);
  const SimulationResult a = simulate(sc);
  EXPECT_GT(a.max_substeps, 4);
  EXPECT_LT(a.max_substeps, 40);
  sc.substeps = 100;
  const SimulationResult b = simulate(sc);
  EXPECT_EQ(b.max_substeps, 100);
  const double dq = (a.q_true - b.q_true).cwiseAbs().maxCoeff();
  EXPECT_LT(dq, 1e-9) << "max |q(4 sub-steps, raised) - q(100 sub-steps)|";
  // Without the friction, nothing is raised.
  sc.substeps = 4;
  sc.plant.coulomb.setZero();
  EXPECT_EQ(simulate(sc).max_substeps, 4);
  // Friction no sub-step count can hold: a clear error, naming the field.
  sc.robot.coulomb_velocity = 1e-12;
  sc.plant.coulomb(6) = 0.3;
  try {
    (void)simulate(sc);
    ADD_FAILURE() << "a friction rate of 3e14 /s was simulated";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("iiwa_excitation.yaml: field 'plant.coulomb': the plant's Coulomb friction is "
                     "too stiff for its inertia"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("raise the robot file's coulomb_velocity (1e-12 rad/s)"), std::string::npos)
        << m;
  }
  const Scenario comau = load_scenario(config("configs/scenarios/paper_exp.yaml"));
  ASSERT_GT(comau.plant.coulomb.cwiseAbs().maxCoeff(), 0);  // friction, on heavy links
  EXPECT_EQ(simulate(comau).max_substeps, comau.substeps);
}

TEST(Simulator, SameSeedSameBitsOtherSeedOtherNoise) {
  Scenario sc = load_scenario(config("configs/scenarios/paper_exp.yaml"));
  sc.duration = 1.0;
  const SimulationResult a = simulate(sc), b = simulate(sc);
  EXPECT_TRUE((a.tau_applied.array() == b.tau_applied.array()).all());
  EXPECT_TRUE((a.q.array() == b.q.array()).all());
  sc.seed += 1;
  const SimulationResult c = simulate(sc);
  EXPECT_FALSE((a.tau_applied.array() == c.tau_applied.array()).all());
}

TEST(Simulator, RegeneratesTheBundledDatasetByteForByte) {
  const Scenario sc = load_scenario(config("configs/scenarios/paper_exp.yaml"));
  const std::string text =
      format_csv(simulation_table(simulate(sc), sc.log, simulation_comments(sc)));
  const std::string bundled = read_input_file(config("datasets/comau/paper_exp.csv"));
  ASSERT_EQ(text.size(), bundled.size());
  EXPECT_TRUE(text == bundled) << "regenerated log differs from the bundled one";
}

TEST(Simulator, QuinticAndCsvReferences) {
  TrajectorySpec tr;
  tr.kind = TrajectorySpec::Kind::quintic;
  tr.times = {0.0, 2.0, 3.0};
  tr.waypoints = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 0)};
  Eigen::VectorXd q, dq, ddq;
  evaluate_reference(tr, 2, 0.0, q, dq, ddq);
  EXPECT_MAT_NEAR(dq, Eigen::Vector2d(0, 0), 1e-12);
  evaluate_reference(tr, 2, 1.0, q, dq, ddq);
  EXPECT_MAT_NEAR(q, Eigen::Vector2d(0.5, -0.5), 1e-12);
  EXPECT_NEAR(dq(0), 15.0 / 8.0 / 2.0, 1e-12);  // s'(½) = 15/8, over 2 s
  evaluate_reference(tr, 2, 2.0, q, dq, ddq);
  EXPECT_MAT_NEAR(q, Eigen::Vector2d(1, -1), 1e-12);
  EXPECT_MAT_NEAR(dq, Eigen::Vector2d(0, 0), 1e-12);
  evaluate_reference(tr, 2, 5.0, q, dq, ddq);
  EXPECT_MAT_NEAR(q, Eigen::Vector2d(1, 0), 0.0);
  // A sampled sine through the CSV path: derivatives by differences.
  TrajectorySpec c;
  c.kind = TrajectorySpec::Kind::csv;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * 1e-3;
    c.times.push_back(t);
    c.waypoints.push_back(Eigen::Vector2d(std::sin(t), std::cos(t)));
  }
  evaluate_reference(c, 2, 1.2345, q, dq, ddq);
  EXPECT_MAT_NEAR(q, Eigen::Vector2d(std::sin(1.2345), std::cos(1.2345)), 1e-6);
  EXPECT_MAT_NEAR(dq, Eigen::Vector2d(std::cos(1.2345), -std::sin(1.2345)), 1e-5);
  EXPECT_MAT_NEAR(ddq, Eigen::Vector2d(-std::sin(1.2345), -std::cos(1.2345)), 1e-4);
}

}  // namespace
