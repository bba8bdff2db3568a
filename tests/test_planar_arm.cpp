/// @file
/// Planar arm model against independent oracles: a recursive Newton–Euler
/// written here, the paper's B(q) formulas, numeric differentiation, and
/// ceres::Jet autodiff through the templated model.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "eigen_matchers.hpp"
#include "hosmo/core/planar_arm.hpp"

namespace {

using hosmo::ArmGeometry;
using hosmo::ArmParameters;
using hosmo::LinkInertial;
using hosmo::PlanarArm;
using hosmo::RegressorExtras;

template <int N>
struct RandomArm {
  ArmGeometry<N> geo;
  std::array<LinkInertial, N> links;
  Eigen::Matrix<double, N, 1> viscous;
};

template <int N>
RandomArm<N> random_arm(std::mt19937& g) {
  std::uniform_real_distribution<double> U(0.2, 1.5);
  RandomArm<N> r;
  for (int i = 0; i < N; ++i) {
    r.geo.length(i) = U(g);
    r.links[i] = {U(g) * 5, r.geo.length(i) * U(g) / 1.5, U(g) * 0.1};
    r.viscous(i) = U(g) * 3;
  }
  r.geo.gravity = 9.81;
  return r;
}

/// Recursive Newton–Euler for a planar chain, from link masses, centres of
/// mass and inertias (no base parameters involved).  Gravity along −y is
/// modelled as an upward base acceleration g.
template <int N>
Eigen::Matrix<double, N, 1> rne(const RandomArm<N>& arm, const Eigen::Matrix<double, N, 1>& q,
                                const Eigen::Matrix<double, N, 1>& dq,
                                const Eigen::Matrix<double, N, 1>& ddq) {
  using V2 = Eigen::Vector2d;
  auto cross = [](const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); };
  std::array<double, N> phi{}, w{}, al{};
  std::array<V2, N + 1> a_joint;
  std::array<V2, N> a_com, u;
  a_joint[0] = V2(0, arm.geo.gravity);
  double p = 0, pw = 0, pa = 0;
  for (int i = 0; i < N; ++i) {
    p += q(i), pw += dq(i), pa += ddq(i);
    phi[i] = p, w[i] = pw, al[i] = pa;
    u[i] = V2(std::cos(p), std::sin(p));
    const V2 up(-std::sin(p), std::cos(p));
    a_com[i] = a_joint[i] + arm.links[i].com * (al[i] * up - w[i] * w[i] * u[i]);
    a_joint[i + 1] = a_joint[i] + arm.geo.length(i) * (al[i] * up - w[i] * w[i] * u[i]);
  }
  Eigen::Matrix<double, N, 1> tau;
  V2 f_next(0, 0);
  double n_next = 0;
  for (int i = N - 1; i >= 0; --i) {
    const auto& L = arm.links[i];
    const V2 F = L.mass * a_com[i];
    const V2 f = F + f_next;
    const double n = L.inertia * al[i] + cross(L.com * u[i], F) +
                     cross(arm.geo.length(i) * u[i], f_next) + n_next;
    tau(i) = n + arm.viscous(i) * dq(i);
    f_next = f, n_next = n;
  }
  return tau;
}

template <int N>
PlanarArm<double, N> model_of(const RandomArm<N>& r) {
  auto p = hosmo::base_parameters<N>(r.geo, r.links);
  p.viscous = r.viscous;
  return PlanarArm<double, N>(r.geo, p);
}

template <typename T>
class PlanarArmN : public ::testing::Test {};
using JointCounts =
    ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>,
                     std::integral_constant<int, 4>, std::integral_constant<int, 6>>;
TYPED_TEST_SUITE(PlanarArmN, JointCounts);

TYPED_TEST(PlanarArmN, InverseDynamicsMatchesRecursiveNewtonEuler) {
  constexpr int N = TypeParam::value;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::mt19937 g(42 + N);
  for (int trial = 0; trial < 50; ++trial) {
    const auto arm = random_arm<N>(g);
    const auto model = model_of(arm);
    const Vec q = Vec::Random() * 3, dq = Vec::Random() * 2, ddq = Vec::Random() * 5;
    const Vec ref = rne(arm, q, dq, ddq);
    EXPECT_MAT_NEAR(model.inverse_dynamics(q, dq, ddq), ref, 1e-9 * (1 + ref.norm()));
  }
}

TYPED_TEST(PlanarArmN, RegressorTimesThetaEqualsInverseDynamics) {
  constexpr int N = TypeParam::value;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Arm = PlanarArm<double, N>;
  std::mt19937 g(7 + N);
  for (int mask = 0; mask < 8; ++mask) {
    const RegressorExtras ex{bool(mask & 1), bool(mask & 2), bool(mask & 4)};
    const auto arm = random_arm<N>(g);
    auto p = model_of(arm).parameters();
    p.coulomb = ex.coulomb ? Vec(Vec::Random().cwiseAbs()) : Vec(Vec::Zero());
    p.armature = ex.armature ? Vec(Vec::Random().cwiseAbs()) : Vec(Vec::Zero());
    p.offset = ex.offset ? Vec(Vec::Random()) : Vec(Vec::Zero());
    const Arm model(arm.geo, p);
    for (int trial = 0; trial < 20; ++trial) {
      const Vec q = Vec::Random() * 3, dq = Vec::Random() * 2, ddq = Vec::Random() * 5;
      typename Arm::Regressor Phi;
      Arm::regressor(arm.geo, ex, q, dq, ddq, Phi);
      ASSERT_EQ(Phi.cols(), (ArmParameters<double, N>::size(ex)));
      const Vec tau = model.inverse_dynamics(q, dq, ddq);
      EXPECT_MAT_NEAR(Vec(Phi * p.to_theta(ex)), tau, 1e-9 * (1 + tau.norm()));
    }
    // θ round trip.
    const auto back = ArmParameters<double, N>::from_theta(p.to_theta(ex), ex);
    EXPECT_MAT_NEAR(back.to_theta(ex), p.to_theta(ex), 0.0);
  }
}

TYPED_TEST(PlanarArmN, InertiaIsSymmetricPositiveDefinite) {
  constexpr int N = TypeParam::value;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::mt19937 g(99 + N);
  for (int trial = 0; trial < 200; ++trial) {
    const auto model = model_of(random_arm<N>(g));
    const Vec q = Vec::Random() * M_PI;
    const auto B = model.inertia(q);
    EXPECT_MAT_NEAR(B, B.transpose(), 1e-12);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(B);
    EXPECT_GT(es.eigenvalues()(0), 0.0);
  }
}

TYPED_TEST(PlanarArmN, InertiaDerivativeMatchesCentralDifferences) {
  constexpr int N = TypeParam::value;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::mt19937 g(5 + N);
  const auto model = model_of(random_arm<N>(g));
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = Vec::Random() * M_PI;
    for (int m = 0; m < N; ++m) {
      const double h = 1e-6;
      Vec qp = q, qm = q;
      qp(m) += h, qm(m) -= h;
      const auto num = ((model.inertia(qp) - model.inertia(qm)) / (2 * h)).eval();
      EXPECT_MAT_NEAR(model.inertia_derivative(q, m), num, 1e-6);
    }
  }
}

TYPED_TEST(PlanarArmN, BdotMinusTwoCIsSkewSymmetricAndCqdotIsCoriolis) {
  constexpr int N = TypeParam::value;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  std::mt19937 g(11 + N);
  const auto model = model_of(random_arm<N>(g));
  for (int trial = 0; trial < 50; ++trial) {
    const Vec q = Vec::Random() * M_PI, dq = Vec::Random() * 3;
    const double h = 1e-6;
    const Mat Bdot = (model.inertia(q + h * dq) - model.inertia(q - h * dq)) / (2 * h);
    const Mat C = model.coriolis_matrix(q, dq);
    const Mat S = Bdot - 2 * C;
    EXPECT_MAT_NEAR(S, Mat(-S.transpose()), 1e-6);
    EXPECT_MAT_NEAR(model.inertia_rate(q, dq), Bdot, 1e-6);
    EXPECT_MAT_NEAR(Vec(C * dq), model.coriolis(q, dq), 1e-9);
    // n(q, q̇) = C q̇ + g + friction.
    EXPECT_MAT_NEAR(model.bias(q, dq), Vec(C * dq + model.gravity(q) + model.friction(dq)), 1e-9);
  }
}

TYPED_TEST(PlanarArmN, ForwardDynamicsInvertsInverseDynamics) {
  constexpr int N = TypeParam::value;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::mt19937 g(3 + N);
  const auto model = model_of(random_arm<N>(g));
  for (int trial = 0; trial < 50; ++trial) {
    const Vec q = Vec::Random() * 3, dq = Vec::Random() * 2, ddq = Vec::Random() * 5;
    const Vec tau = model.inverse_dynamics(q, dq, ddq);
    EXPECT_MAT_NEAR(model.forward_dynamics(q, dq, tau), ddq, 1e-8);
  }
}

TYPED_TEST(PlanarArmN, GravityIsGradientOfPotential) {
  constexpr int N = TypeParam::value;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::mt19937 g(17 + N);
  const auto model = model_of(random_arm<N>(g));
  const Vec q = Vec::Random() * 3;
  Vec num;
  for (int i = 0; i < N; ++i) {
    Vec qp = q, qm = q;
    qp(i) += 1e-6, qm(i) -= 1e-6;
    num(i) = (model.potential_energy(qp) - model.potential_energy(qm)) / 2e-6;
  }
  EXPECT_MAT_NEAR(model.gravity(q), num, 1e-6);
}

// The paper's three-link case, written out from ARCHITECTURE.md's formulas.
TEST(PlanarArm3, InertiaMatchesThePapersFormulas) {
  ArmGeometry<3> geo;
  geo.length << 0.65, 0.6576, 0.34;
  Eigen::Matrix<double, 9, 1> g9;
  g9 << 0.297, 10.07, 87.91, 57.03, 9.21, 0.316, 66.3, 14.71, 8.29;
  const auto p = ArmParameters<double, 3>::from_theta(g9, {});
  const PlanarArm<double, 3> arm(geo, p);
  const double l1 = 0.65, l2 = 0.6576;
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d q(U(gen), U(gen), U(gen));
    const double c2 = std::cos(q(1)), c3 = std::cos(q(2)), c23 = std::cos(q(1) + q(2));
    double y[10];  // 1-based γ
    for (int i = 1; i <= 9; ++i) y[i] = g9(i - 1);
    Eigen::Matrix3d B;
    B(0, 0) = y[3] + 2 * l1 * y[5] * c2 + 2 * l1 * y[6] * c23 + 2 * l2 * y[6] * c3;
    B(0, 1) = y[2] + l1 * y[5] * c2 + l1 * y[6] * c23 + 2 * l2 * y[6] * c3;
    B(0, 2) = y[1] + l1 * y[6] * c23 + l2 * y[6] * c3;
    B(1, 1) = y[2] + 2 * l2 * y[6] * c3;
    B(1, 2) = y[1] + l2 * y[6] * c3;
    B(2, 2) = y[1];
    B(1, 0) = B(0, 1), B(2, 0) = B(0, 2), B(2, 1) = B(1, 2);
    EXPECT_MAT_NEAR(arm.inertia(q), B, 1e-12);
    const double g1 = 9.81 * (y[4] * std::cos(q(0)) + y[5] * std::cos(q(0) + q(1)) +
                              y[6] * std::cos(q(0) + q(1) + q(2)));
    EXPECT_NEAR(arm.gravity(q)(0), g1, 1e-10);
    const Eigen::Vector3d dq(0.3, -0.2, 0.5);
    EXPECT_NEAR(arm.friction(dq)(1), 14.71 * -0.2, 1e-12);
  }
}

TEST(PlanarArm3, BaseParametersFollowTableI) {
  ArmGeometry<3> geo;
  geo.length << 0.65, 0.6576, 0.34;
  const std::array<LinkInertial, 3> L{{{30, 0.3, 2.0}, {15, 0.25, 0.8}, {3, 0.1, 0.05}}};
  const auto p = hosmo::base_parameters<3>(geo, L);
  const auto th = p.to_theta({});
  const double l1 = 0.65, l2 = 0.6576;
  const double m1 = 30, b1 = 0.3, J1 = 2, m2 = 15, b2 = 0.25, J2 = 0.8, m3 = 3, b3 = 0.1, J3 = 0.05;
  EXPECT_NEAR(th(0), m3 * b3 * b3 + J3, 1e-12);
  EXPECT_NEAR(th(1), J3 + m3 * (l2 * l2 + b3 * b3) + J2 + m2 * b2 * b2, 1e-12);
  EXPECT_NEAR(
      th(2),
      J3 + m3 * (l1 * l1 + l2 * l2 + b3 * b3) + J2 + m2 * (l1 * l1 + b2 * b2) + J1 + m1 * b1 * b1,
      1e-12);
  EXPECT_NEAR(th(3), m1 * b1 + m2 * l1 + m3 * l1, 1e-12);
  EXPECT_NEAR(th(4), m2 * b2 + m3 * l2, 1e-12);
  EXPECT_NEAR(th(5), m3 * b3, 1e-12);
}

TEST(PlanarArm3, JetAutodiffMatchesNumericDerivative) {
  using J = ceres::Jet<double, 3>;
  std::mt19937 g(23);
  const auto arm = random_arm<3>(g);
  const auto md = model_of(arm);
  const PlanarArm<J, 3> mj(arm.geo, md.parameters().cast<J>());
  const Eigen::Vector3d q(0.3, -0.7, 1.1), dq(0.5, -0.4, 0.9), ddq(1.0, 2.0, -1.5);
  Eigen::Matrix<J, 3, 1> qj;
  for (int i = 0; i < 3; ++i) qj(i) = J(q(i), i);
  const auto tau = mj.inverse_dynamics(qj, dq.cast<J>(), ddq.cast<J>());
  for (int i = 0; i < 3; ++i)
    for (int m = 0; m < 3; ++m) {
      Eigen::Vector3d qp = q, qm = q;
      qp(m) += 1e-6, qm(m) -= 1e-6;
      const double num =
          (md.inverse_dynamics(qp, dq, ddq)(i) - md.inverse_dynamics(qm, dq, ddq)(i)) / 2e-6;
      EXPECT_NEAR(tau(i).v(m), num, 1e-5 * (1 + std::abs(num)));
    }
  // The regressor passes Jets through too.
  PlanarArm<J, 3>::Regressor Phi;
  PlanarArm<J, 3>::regressor(arm.geo, {true, true, true}, qj, dq.cast<J>(), ddq.cast<J>(), Phi);
  EXPECT_EQ(Phi.cols(), 17);  // 9 + 3 Coulomb + 2 armature (joints 2, 3) + 3 offsets
}

}  // namespace
