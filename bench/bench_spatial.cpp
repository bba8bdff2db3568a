/// @file
/// The 7-joint spatial chain (Panda modified DH, made-up inertias): B and n
/// together (the observer's model terms), with Ḃ (the momentum observer's),
/// inverse dynamics, the regressor, and the same B and n from Orocos KDL
/// (ChainDynParam: JntToMass + JntToCoriolis + JntToGravity), the anchor the
/// spatial runtime is measured against (docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <memory>
#include <string>
#include <vector>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/core/spatial_chain.hpp"
#include "hosmo/core/spatial_model.hpp"
#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/robot.hpp"
#include "panda_observer.hpp"
#include "states.hpp"

namespace {

constexpr int N = 7;
using Chain = hosmo::SpatialChain<double, N>;
using Vec = Chain::Vec;
const double kA[] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
const double kD[] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
const double kAlpha[] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2};
const double kMass[] = {4.97, 0.65, 3.23, 3.59, 1.23, 1.67, 0.74};

using States = hosmo::bench::States<Vec>;

Eigen::Vector3d com(int i) { return Eigen::Vector3d(0.01 * i, -0.02, 0.03 - 0.005 * i); }
Eigen::Matrix3d inertia(int i) {
  Eigen::Matrix3d I = Eigen::Vector3d(0.02, 0.025, 0.015).asDiagonal();
  I(0, 1) = I(1, 0) = 0.001 * i;
  return I;
}

Chain panda() {
  std::array<hosmo::DhJoint, N> table{};
  hosmo::ChainParameters<double, N> p;
  for (int i = 0; i < N; ++i) {
    table[static_cast<std::size_t>(i)] = {kA[i], kAlpha[i], kD[i], 0.0};
    p.links[static_cast<std::size_t>(i)] =
        hosmo::LinkParameters<double>::from_com(kMass[i], com(i), inertia(i));
    p.viscous(i) = 0.5;
  }
  return Chain(hosmo::ChainGeometry<N>::modified_dh(table), p);
}

KDL::Frame alpha_a(double alpha, double a) {
  return KDL::Frame(KDL::Rotation::RotX(alpha)) * KDL::Frame(KDL::Vector(a, 0, 0));
}

KDL::Chain panda_kdl() {
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), alpha_a(kAlpha[0], kA[0])));
  for (int i = 0; i < N; ++i) {
    const KDL::Frame next = i + 1 < N ? alpha_a(kAlpha[i + 1], kA[i + 1]) : KDL::Frame::Identity();
    const Eigen::Vector3d cm = com(i);
    const Eigen::Matrix3d I = inertia(i);
    const KDL::RigidBodyInertia in_link(
        kMass[i], KDL::Vector(cm.x(), cm.y(), cm.z()),
        KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                              KDL::Frame(KDL::Vector(0, 0, kD[i])) * next,
                              next.Inverse() * in_link));
  }
  return c;
}

void BM_SpatialInertiaAndBias(benchmark::State& st) {
  const Chain chain = panda();
  const States s;
  Chain::Mat B;
  Vec n;
  std::size_t i = 0;
  for (auto _ : st) {
    chain.inertia_and_bias(s.q[i & 1023], s.dq[i & 1023], B, n);
    benchmark::DoNotOptimize(B.data());
    benchmark::DoNotOptimize(n.data());
    ++i;
  }
}
BENCHMARK(BM_SpatialInertiaAndBias)->Arg(7);

void BM_SpatialInertiaBiasAndRate(benchmark::State& st) {
  const Chain chain = panda();
  const States s;
  Chain::Mat B, Bdot;
  Vec n;
  std::size_t i = 0;
  for (auto _ : st) {
    chain.inertia_bias_and_rate(s.q[i & 1023], s.dq[i & 1023], B, n, Bdot);
    benchmark::DoNotOptimize(Bdot.data());
    ++i;
  }
}
BENCHMARK(BM_SpatialInertiaBiasAndRate)->Arg(7);

void BM_SpatialInverseDynamics(benchmark::State& st) {
  const Chain chain = panda();
  const States s;
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        chain.inverse_dynamics(s.q[i & 1023], s.dq[i & 1023], s.ddq[i & 1023]));
    ++i;
  }
}
BENCHMARK(BM_SpatialInverseDynamics)->Arg(7);

void BM_SpatialRegressor(benchmark::State& st) {
  const Chain chain = panda();
  const States s;
  Chain::Regressor Phi;
  std::size_t i = 0;
  for (auto _ : st) {
    chain.regressor(s.q[i & 1023], s.dq[i & 1023], s.ddq[i & 1023], Phi);
    benchmark::DoNotOptimize(Phi.data());
    ++i;
  }
}
BENCHMARK(BM_SpatialRegressor)->Arg(7);

void BM_KdlInertiaAndBias(benchmark::State& st) {
  const KDL::Chain c = panda_kdl();
  KDL::ChainDynParam dyn(c, KDL::Vector(0, 0, -9.81));
  const States s;
  KDL::JntArray q(N), dq(N), cor(N), g(N);
  KDL::JntSpaceInertiaMatrix M(N);
  std::size_t i = 0;
  for (auto _ : st) {
    q.data = s.q[i & 1023];
    dq.data = s.dq[i & 1023];
    dyn.JntToMass(q, M);
    dyn.JntToCoriolis(q, dq, cor);
    dyn.JntToGravity(q, g);
    benchmark::DoNotOptimize(M.data.data());
    benchmark::DoNotOptimize(cor.data.data());
    ++i;
  }
}
BENCHMARK(BM_KdlInertiaAndBias)->Arg(7);

// --- the 7-joint runtime step ----------------------------------------------

namespace runtime {

using K = hosmo::ObserverKind;
using Vec7 = Eigen::Matrix<double, 7, 1>;

/// The bundled Panda as it is deployed (tests/panda_observer.hpp).
using hosmo::test::panda_config;

/// B and n of a 7-joint chain from Orocos KDL (ChainDynParam: JntToMass,
/// JntToCoriolis, JntToGravity), as a model of the runtime interface so
/// that the same observer steps on it.  Ḃ (the momentum observer's) by a
/// forward difference of JntToMass along q̇.  Benchmark anchor only.
class KdlArm {
 public:
  using scalar_type = double;
  using Vec = Vec7;
  using Mat = Eigen::Matrix<double, 7, 7>;
  using Regressor = Eigen::Matrix<double, 7, Eigen::Dynamic>;
  static constexpr int kJoints = 7;

  KdlArm() : KdlArm(panda_kdl()) {}  // the observers it does not run hold one too
  explicit KdlArm(const KDL::Chain& c) : s_(std::make_shared<State>(c)) {}

  void inertia_and_bias(const Vec& q, const Vec& dq, Mat& B, Vec& n) const noexcept {
    s_->q.data = q;
    s_->dq.data = dq;
    s_->dyn.JntToMass(s_->q, s_->M);
    s_->dyn.JntToCoriolis(s_->q, s_->dq, s_->c);
    s_->dyn.JntToGravity(s_->q, s_->g);
    B = s_->M.data;
    n = s_->c.data + s_->g.data;
  }
  void inertia_bias_and_rate(const Vec& q, const Vec& dq, Mat& B, Vec& n,
                             Mat& Bdot) const noexcept {
    inertia_and_bias(q, dq, B, n);
    constexpr double eps = 1e-6;
    s_->q.data = q + eps * dq;
    s_->dyn.JntToMass(s_->q, s_->M);
    Bdot = (s_->M.data - B) / eps;
  }
  [[nodiscard]] Mat inertia(const Vec& q) const noexcept {
    Mat B;
    Vec n;
    inertia_and_bias(q, Vec::Zero(), B, n);
    return B;
  }
  [[nodiscard]] Vec bias(const Vec& q, const Vec& dq) const noexcept {
    Mat B;
    Vec n;
    inertia_and_bias(q, dq, B, n);
    return n;
  }
  [[nodiscard]] Vec inverse_dynamics(const Vec& q, const Vec& dq, const Vec& ddq) const noexcept {
    Mat B;
    Vec n;
    inertia_and_bias(q, dq, B, n);
    return B * ddq + n;
  }
  [[nodiscard]] Vec forward_dynamics(const Vec& q, const Vec& dq, const Vec& tau) const noexcept {
    Mat B;
    Vec n;
    inertia_and_bias(q, dq, B, n);
    return B.ldlt().solve(tau - n);
  }
  void regressor(const Vec&, const Vec&, const Vec&, Regressor& Phi) const noexcept {
    Phi.resize(7, 0);  // not parameter-linear here: the step does not use it
  }
  [[nodiscard]] int parameter_count() const noexcept { return 0; }
  [[nodiscard]] std::vector<std::string> parameter_names() const { return {}; }

 private:
  struct State {
    explicit State(const KDL::Chain& ch)
        : chain(ch), dyn(chain, KDL::Vector(0, 0, -9.81)), q(7), dq(7), c(7), g(7), M(7) {}
    KDL::Chain chain;  // ChainDynParam keeps a reference to it
    KDL::ChainDynParam dyn;
    KDL::JntArray q, dq, c, g;
    KDL::JntSpaceInertiaMatrix M;
  };
  std::shared_ptr<State> s_;
};
static_assert(hosmo::RuntimeModel<KdlArm>);

/// A slow, smooth Panda motion around a reachable pose, with the torques
/// that hold it (so the observer works as it does on a real run).
struct Inputs {
  std::vector<Vec7> q, tau;
  explicit Inputs(const hosmo::ObserverConfig& c) {
    const auto arm = hosmo::ModelFactory<hosmo::SpatialModel<double, 7>>::make(c.robot);
    const Vec7 q0 = (Vec7() << 0.1, -0.3, 0.2, -1.8, 0.1, 1.6, 0.3).finished();
    for (int k = 0; k < 4096; ++k) {
      const double t = k * 1e-3;
      Vec7 qk, dqk, ddqk;
      for (int i = 0; i < 7; ++i) {
        const double w = 1.0 + 0.3 * i;
        qk(i) = q0(i) + 0.2 * std::sin(w * t);
        dqk(i) = 0.2 * w * std::cos(w * t);
        ddqk(i) = -0.2 * w * w * std::sin(w * t);
      }
      q.push_back(qk);
      tau.push_back(arm.inverse_dynamics(qk, dqk, ddqk));
    }
  }
};

template <class Dg>
void step_mean(benchmark::State& st, Dg& dg, const Inputs& in) {
  dg.reset(in.q[0]);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto s = dg.step(in.q[k & 4095], in.tau[k & 4095]);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(dg.fault_estimate().data());
    if (++k % 4096 == 0) dg.reset(in.q[0]);
  }
}

using Deployed = hosmo::DiagnoserFor<hosmo::SpatialModel<double, 7>>;
using WithKdl = hosmo::DiagnoserFor<KdlArm>;

/// The deployed runtime: DiagnoserFor<SpatialModel<double, 7>> of the
/// bundled Panda (model terms, observer, fault estimate, alarms).
void BM_SpatialStep(benchmark::State& st, K kind) {
  const hosmo::ObserverConfig c = panda_config(kind);
  Deployed dg(c);
  step_mean(st, dg, Inputs(c));
}
/// The same observer with its B and n from KDL.
void BM_SpatialStepKdl(benchmark::State& st, K kind) {
  const hosmo::ObserverConfig c = panda_config(kind);
  WithKdl dg(c, KdlArm(panda_kdl()));
  step_mean(st, dg, Inputs(c));
}
void BM_SpatialStepWorst(benchmark::State& st, K kind) {
  const hosmo::ObserverConfig c = panda_config(kind);
  Deployed dg(c);
  const Inputs in(c);
  hosmo::bench::time_steps(st, dg, in.q, in.tau, 200000);  // 2·10⁵ steps
}
/// The 7-joint Super-Twisting step with each decision kind.
void BM_SpatialDecisionStep(benchmark::State& st, hosmo::DecisionKind kind) {
  hosmo::ObserverConfig c = panda_config(K::super_twisting);
  hosmo::test::set_sample_decision(c, kind);
  Deployed dg(c);
  step_mean(st, dg, Inputs(c));
}
/// The tuner's inner loop on a 7-joint arm: replay_estimates of the bundled
/// Panda fault run (12 s at 1 kHz, libfranka stamps, lost samples bridged),
/// computing every model term (Arg 0) or reading the terms kept from a
/// first replay (Arg 1), as every evaluation after a tune's first does.
/// items_per_second: logged samples per second, one core.
void BM_SpatialReplay(benchmark::State& st, K kind) {
  const hosmo::ObserverConfig c = panda_config(kind);
  hosmo::JointLog log = hosmo::read_log(
      std::string(HOSMO_SOURCE_DIR) + "/datasets/panda/faults.csv", c.robot, 2, true);
  hosmo::check_sample_times(log, c.robot, c.sample_time);
  const bool kept = st.range(0) != 0;
  hosmo::ReplayTerms terms;
  Eigen::MatrixXd est;
  std::vector<long> resets;
  if (kept) hosmo::replay_estimates(c, log, est, resets, nullptr, &terms);
  for (auto _ : st) {
    hosmo::replay_estimates(c, log, est, resets, nullptr, kept ? &terms : nullptr);
    benchmark::DoNotOptimize(est.data());
  }
  st.SetItemsProcessed(st.iterations() * log.samples());
}
BENCHMARK_CAPTURE(BM_SpatialReplay, super_twisting, K::super_twisting)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SpatialReplay, sub_optimal, K::sub_optimal)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SpatialReplay, momentum, K::momentum)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_SpatialDecisionStep, adaptive, hosmo::DecisionKind::adaptive)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialDecisionStep, motion, hosmo::DecisionKind::motion)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialDecisionStep, cusum, hosmo::DecisionKind::cusum)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialStep, super_twisting, K::super_twisting)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialStep, sub_optimal, K::sub_optimal)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialStep, momentum, K::momentum)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialStepKdl, super_twisting, K::super_twisting)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialStepKdl, sub_optimal, K::sub_optimal)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialStepKdl, momentum, K::momentum)->Arg(7);
BENCHMARK_CAPTURE(BM_SpatialStepWorst, super_twisting, K::super_twisting)
    ->Arg(7)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SpatialStepWorst, sub_optimal, K::sub_optimal)
    ->Arg(7)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SpatialStepWorst, momentum, K::momentum)
    ->Arg(7)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace runtime

}  // namespace
