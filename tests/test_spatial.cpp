/// @file
/// The spatial chain (hosmo/core/spatial_chain.hpp) against independent
/// oracles: the planar model it must reduce to, B by Newton–Euler columns
/// against the composite rigid body algorithm, C q̇ against the Lagrangian
/// form from numerically differentiated B, g against the gradient of a
/// potential energy computed by a separately written forward kinematics, a
/// prismatic joint with a known answer, the regressor, and forward dynamics.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>

#include "hosmo/core/base_parameters.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/model_interface.hpp"
#include "hosmo/core/momentum.hpp"
#include "hosmo/core/planar_arm.hpp"
#include "hosmo/core/spatial_chain.hpp"
#include "spatial_fixtures.hpp"

namespace {

using hosmo::ChainGeometry;
using hosmo::ChainParameters;
using hosmo::DhJoint;
using hosmo::JointType;
using hosmo::LinkParameters;
using hosmo::SpatialChain;

static_assert(hosmo::ArmModel<SpatialChain<double, 7>>, "the spatial chain models the interface");
static_assert(hosmo::RuntimeModel<SpatialChain<double, 7>>, "and the runtime's fused forms");

using hosmo::test::panda_dh;
using hosmo::test::panda_geometry;

template <int N>
ChainParameters<double, N> random_parameters(std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ChainParameters<double, N> p;
  for (int i = 0; i < N; ++i) {
    const hosmo::test::RandomLink l = hosmo::test::random_link(gen);
    p.links[static_cast<std::size_t>(i)] =
        LinkParameters<double>::from_com(l.mass, l.com, l.inertia_com);
    p.viscous(i) = 0.5 + u(gen) * 0.2;
    p.coulomb(i) = 1.0 + u(gen) * 0.5;
    p.armature(i) = 0.1 + 0.05 * u(gen);
    p.offset(i) = 0.2 * u(gen);
  }
  return p;
}

template <int N>
Eigen::Matrix<double, N, 1> random_vector(std::uint32_t seed, double scale) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = u(gen);
  return v;
}

// A second forward kinematics, written from the DH definition with Eigen's
// AngleAxis: the pose of every link frame in the base.
template <int N>
void link_poses(const std::array<DhJoint, N>& table, const Eigen::Matrix<double, N, 1>& q,
                std::array<Eigen::Isometry3d, N>& T) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < N; ++i) {
    const DhJoint& j = table[static_cast<std::size_t>(i)];
    const bool rev = j.type == JointType::revolute;
    X = X * Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX()) * Eigen::Translation3d(j.a, 0, 0) *
        Eigen::AngleAxisd(rev ? q(i) + j.theta : j.theta, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0, 0, rev ? j.d : q(i) + j.d);
    T[static_cast<std::size_t>(i)] = X;
  }
}

template <int N>
double potential_energy(const std::array<DhJoint, N>& table, const ChainGeometry<N>& g,
                        const ChainParameters<double, N>& p, const Eigen::Matrix<double, N, 1>& q) {
  std::array<Eigen::Isometry3d, N> T;
  link_poses<N>(table, q, T);
  double U = 0;
  for (int i = 0; i < N; ++i) {
    const auto& l = p.links[static_cast<std::size_t>(i)];
    const Eigen::Isometry3d& X = T[static_cast<std::size_t>(i)];
    // m g·(p + R c) with m c = h
    U -= g.gravity.dot(l.mass * X.translation() + X.linear() * l.first_moment);
  }
  return U;
}

TEST(SpatialChain, PlanarConfigurationEqualsThePlanarArm) {
  // Three parallel z axes, links along x, gravity along −y: the planar arm.
  const double l[] = {0.65, 0.6576, 0.34};
  ChainGeometry<3> g = ChainGeometry<3>::modified_dh(
      {DhJoint{0.0, 0.0, 0.0, 0.0}, DhJoint{l[0], 0.0, 0.0, 0.0}, DhJoint{l[1], 0.0, 0.0, 0.0}});
  g.gravity = Eigen::Vector3d(0, -9.81, 0);
  const double m[] = {40.0, 25.0, 8.0}, b[] = {0.3, 0.35, 0.15}, J[] = {2.0, 1.2, 0.3};
  ChainParameters<double, 3> p;
  std::array<hosmo::LinkInertial, 3> links{};
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix3d Ic = Eigen::Vector3d(0.5, 0.7, J[i]).asDiagonal();
    p.links[static_cast<std::size_t>(i)] =
        LinkParameters<double>::from_com(m[i], Eigen::Vector3d(b[i], 0, 0), Ic);
    links[static_cast<std::size_t>(i)] = {m[i], b[i], J[i]};
    p.viscous(i) = 3.0 + i;
  }
  hosmo::ArmGeometry<3> pg;
  pg.length << l[0], l[1], l[2];
  auto pp = hosmo::base_parameters<3>(pg, links);
  pp.viscous = p.viscous;
  const hosmo::PlanarArm<double, 3> planar(pg, pp);
  const SpatialChain<double, 3> chain(g, p);
  for (std::uint32_t s = 0; s < 20; ++s) {
    const Eigen::Vector3d q = random_vector<3>(s, M_PI), dq = random_vector<3>(100 + s, 2.0),
                          ddq = random_vector<3>(200 + s, 5.0);
    const Eigen::Vector3d a = chain.inverse_dynamics(q, dq, ddq),
                          e = planar.inverse_dynamics(q, dq, ddq);
    EXPECT_LT((a - e).norm(), 1e-10 * (1 + e.norm())) << a.transpose() << " vs " << e.transpose();
    EXPECT_LT((chain.inertia(q) - planar.inertia(q)).norm(), 1e-12 * planar.inertia(q).norm());
  }
}

TEST(SpatialChain, CompositeInertiaEqualsNewtonEulerColumns) {
  ChainGeometry<7> g = panda_geometry();
  const auto p = random_parameters<7>(3);
  const SpatialChain<double, 7> chain(g, p);
  using Vec = SpatialChain<double, 7>::Vec;
  for (std::uint32_t s = 0; s < 10; ++s) {
    const Vec q = random_vector<7>(s, M_PI);
    const auto B = chain.inertia(q);
    const Vec tau0 = chain.inverse_dynamics(q, Vec::Zero(), Vec::Zero());
    for (int j = 0; j < 7; ++j) {
      const Vec col = chain.inverse_dynamics(q, Vec::Zero(), Vec::Unit(j)) - tau0;
      EXPECT_LT((B.col(j) - col).norm(), 1e-12 * (1 + B.norm())) << "column " << j;
    }
    EXPECT_LT((B - B.transpose()).norm(), 1e-14 * B.norm());
    using Solver = Eigen::SelfAdjointEigenSolver<SpatialChain<double, 7>::Mat>;
    EXPECT_GT(Solver(B).eigenvalues()(0), 0.0);
  }
}

TEST(SpatialChain, CoriolisEqualsTheLagrangianFormOfNumericallyDifferentiatedB) {
  ChainGeometry<7> g = panda_geometry();
  g.gravity.setZero();
  auto p = random_parameters<7>(5);
  p.viscous.setZero();
  p.coulomb.setZero();
  p.offset.setZero();
  const SpatialChain<double, 7> chain(g, p);
  using Vec = SpatialChain<double, 7>::Vec;
  using Mat = SpatialChain<double, 7>::Mat;
  const double h = 1e-6;
  for (std::uint32_t s = 0; s < 5; ++s) {
    const Vec q = random_vector<7>(10 + s, M_PI), dq = random_vector<7>(20 + s, 1.5);
    // C q̇ = Ḃ q̇ − ½ ∂(q̇ᵀ B q̇)/∂q
    Mat Bdot = Mat::Zero();
    Vec grad;
    for (int k = 0; k < 7; ++k) {
      const Mat dB =
          (chain.inertia(q + h * Vec::Unit(k)) - chain.inertia(q - h * Vec::Unit(k))) / (2 * h);
      Bdot += dB * dq(k);
      grad(k) = 0.5 * dq.dot(dB * dq);
    }
    const Vec expected = Bdot * dq - grad;
    const Vec got = chain.bias(q, dq);
    EXPECT_LT((got - expected).norm(), 1e-6 * (1 + expected.norm()))
        << got.transpose() << "\n vs " << expected.transpose();
  }
}

TEST(SpatialChain, GravityIsTheGradientOfThePotentialEnergy) {
  ChainGeometry<7> g = panda_geometry();
  g.gravity = Eigen::Vector3d(0.3, -0.2, -9.81);  // a tilted base too
  const auto p = random_parameters<7>(7);
  const SpatialChain<double, 7> chain(g, p);
  using Vec = SpatialChain<double, 7>::Vec;
  const double h = 1e-6;
  for (std::uint32_t s = 0; s < 5; ++s) {
    const Vec q = random_vector<7>(30 + s, M_PI);
    Vec grad;
    for (int k = 0; k < 7; ++k)
      grad(k) = (potential_energy<7>(panda_dh(), g, p, Vec(q + h * Vec::Unit(k))) -
                 potential_energy<7>(panda_dh(), g, p, Vec(q - h * Vec::Unit(k)))) /
                (2 * h);
    const Vec got = chain.gravity(q);
    EXPECT_LT((got - grad).norm(), 1e-6 * (1 + grad.norm()))
        << got.transpose() << "\n vs " << grad.transpose();
  }
  // and the flange agrees with the second forward kinematics
  const Vec q = random_vector<7>(99, M_PI);
  std::array<Eigen::Isometry3d, 7> T;
  link_poses<7>(panda_dh(), q, T);
  Eigen::Matrix3d R;
  Eigen::Vector3d pos;
  chain.flange(q, R, pos);
  EXPECT_LT((pos - T[6].translation()).norm(), 1e-12);
  EXPECT_LT((R - T[6].linear()).norm(), 1e-12);
}

TEST(SpatialChain, APrismaticJointLiftsItsMassAgainstGravity) {
  // A vertical slide carrying a revolute joint whose link is balanced
  // (CoM on its axis): the slide needs (m1 + m2)(q̈1 + g) + fv q̇1.
  const ChainGeometry<2> g =
      ChainGeometry<2>::modified_dh({DhJoint{0.0, 0.0, 0.0, 0.0, JointType::prismatic},
                                     DhJoint{0.0, 0.0, 0.1, 0.0, JointType::revolute}});
  ChainParameters<double, 2> p;
  p.links[0] = LinkParameters<double>::from_com(3.0, Eigen::Vector3d(0.1, 0, 0),
                                                Eigen::Matrix3d::Identity() * 0.01);
  p.links[1] = LinkParameters<double>::from_com(2.0, Eigen::Vector3d::Zero(),
                                                Eigen::Vector3d(0.1, 0.1, 0.05).asDiagonal());
  p.viscous << 4.0, 0.0;
  const SpatialChain<double, 2> chain(g, p);
  const Eigen::Vector2d q(0.4, 1.0), dq(0.5, 3.0), ddq(2.0, -1.0);
  const Eigen::Vector2d tau = chain.inverse_dynamics(q, dq, ddq);
  EXPECT_NEAR(tau(0), 5.0 * (2.0 + 9.81) + 4.0 * 0.5, 1e-12);
  EXPECT_NEAR(tau(1), 0.05 * -1.0, 1e-12);  // ZZ2 q̈2, nothing else about a vertical axis
}

TEST(SpatialChain, RegressorTimesThetaIsTheInverseDynamics) {
  ChainGeometry<7> g = panda_geometry();
  g.joints[3].type = JointType::prismatic;  // and one prismatic joint in the chain
  const auto p = random_parameters<7>(11);
  hosmo::RegressorExtras extras;
  extras.coulomb = extras.armature = extras.offset = true;
  const SpatialChain<double, 7> chain(g, p, extras);
  using Vec = SpatialChain<double, 7>::Vec;
  const Eigen::VectorXd theta = p.to_theta(extras);
  ASSERT_EQ(theta.size(), chain.parameter_count());
  ASSERT_EQ(chain.parameter_names().size(), static_cast<std::size_t>(theta.size()));
  EXPECT_EQ(chain.parameter_names()[9], "M1");
  EXPECT_EQ(chain.parameter_names()[70], "fv1");
  const auto back = ChainParameters<double, 7>::from_theta(theta, extras);
  EXPECT_EQ(back.to_theta(extras), theta);
  SpatialChain<double, 7>::Regressor Phi;
  for (std::uint32_t s = 0; s < 10; ++s) {
    const Vec q = random_vector<7>(40 + s, M_PI), dq = random_vector<7>(50 + s, 2.0),
              ddq = random_vector<7>(60 + s, 4.0);
    chain.regressor(q, dq, ddq, Phi);
    const Vec tau = chain.inverse_dynamics(q, dq, ddq);
    EXPECT_LT((Phi * theta - tau).norm(), 1e-10 * (1 + tau.norm()));
  }
}

TEST(SpatialChain, ForwardDynamicsInvertsInverseDynamicsAndIsNoexcept) {
  const SpatialChain<double, 7> chain(panda_geometry(), random_parameters<7>(13));
  using Vec = SpatialChain<double, 7>::Vec;
  const Vec q = random_vector<7>(70, M_PI), dq = random_vector<7>(71, 2.0),
            ddq = random_vector<7>(72, 4.0);
  const Vec tau = chain.inverse_dynamics(q, dq, ddq);
  EXPECT_LT((chain.forward_dynamics(q, dq, tau) - ddq).norm(), 1e-9 * (1 + ddq.norm()));
  static_assert(noexcept(chain.inverse_dynamics(q, dq, ddq)));
  static_assert(noexcept(chain.inertia(q)));
  static_assert(noexcept(chain.forward_dynamics(q, dq, tau)));
}

// Base parameters: the count the structure implies, and Φ₁ β = Φ θ on
// states the factorisation never saw.
template <int N>
void expect_base_parameters_reproduce_the_torques(const SpatialChain<double, N>& chain,
                                                  const hosmo::BaseParameters& b) {
  using Vec = typename SpatialChain<double, N>::Vec;
  const Eigen::VectorXd theta = chain.parameters().to_theta(chain.extras());
  const Eigen::VectorXd beta = b.combination * theta;
  typename SpatialChain<double, N>::Regressor Phi;
  for (std::uint32_t s = 0; s < 10; ++s) {
    const Vec q = random_vector<N>(500 + s, M_PI), dq = random_vector<N>(600 + s, 2.0),
              ddq = random_vector<N>(700 + s, 4.0);
    chain.regressor(q, dq, ddq, Phi);
    Eigen::VectorXd via_base = Eigen::VectorXd::Zero(N);
    for (int i = 0; i < b.rank; ++i)
      via_base += Phi.col(b.independent[static_cast<std::size_t>(i)]) * beta(i);
    const Vec tau = Phi * theta;
    EXPECT_LT((via_base - tau).norm(), 1e-8 * (1 + tau.norm()));
  }
}

TEST(BaseParameters, APlanarChainHasThreePerLinkPlusFriction) {
  ChainGeometry<3> g = ChainGeometry<3>::modified_dh(
      {DhJoint{}, DhJoint{0.65, 0.0, 0.0, 0.0}, DhJoint{0.6576, 0.0, 0.0, 0.0}});
  g.gravity = Eigen::Vector3d(0, -9.81, 0);
  const SpatialChain<double, 3> chain(g, random_parameters<3>(21));
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(3, -M_PI), hi = -lo;
  const hosmo::BaseParameters b = hosmo::base_parameters(chain, lo, hi, 2.0, 5.0);
  EXPECT_EQ(b.rank, 12);  // ZZ_iR, MX_iR, MY_iR per link, fv_i
  expect_base_parameters_reproduce_the_torques(chain, b);
  // Without gravity, link 1's first moments leave: 10.
  g.gravity.setZero();
  EXPECT_EQ(
      hosmo::base_parameters(SpatialChain<double, 3>(g, random_parameters<3>(21)), lo, hi, 2.0, 5.0)
          .rank,
      10);
}

// The COMAU arm of the paper as a spatial chain: with its links' centres of
// mass on the link axes (MY_i = 0, Table I's model) the chain's base set is
// exactly Table I's nine γ (six inertial, three viscous), spanning the same
// regressor space as the planar model; the three MY_iR that Table I sets to
// zero are the only directions the chain adds.
TEST(BaseParameters, TheComauChainSpansExactlyTableOnesNineGammas) {
  const double l[] = {0.65, 0.6576, 0.34};
  ChainGeometry<3> g = ChainGeometry<3>::modified_dh(
      {DhJoint{}, DhJoint{l[0], 0.0, 0.0, 0.0}, DhJoint{l[1], 0.0, 0.0, 0.0}});
  g.gravity = Eigen::Vector3d(0, -9.81, 0);
  const SpatialChain<double, 3> chain(g, random_parameters<3>(21));
  hosmo::ArmGeometry<3> pg;
  pg.length << l[0], l[1], l[2];
  const hosmo::PlanarArm<double, 3> planar(pg, hosmo::ArmParameters<double, 3>{});
  constexpr int S = 300;
  Eigen::MatrixXd Ws(3 * S, chain.parameter_count()), Wp(3 * S, planar.parameter_count());
  for (int s = 0; s < S; ++s) {
    const auto q = random_vector<3>(1000 + s, M_PI), dq = random_vector<3>(2000 + s, 2.0),
               ddq = random_vector<3>(3000 + s, 5.0);
    SpatialChain<double, 3>::Regressor Ys;
    hosmo::PlanarArm<double, 3>::Regressor Yp;
    chain.regressor(q, dq, ddq, Ys);
    planar.regressor(q, dq, ddq, Yp);
    Ws.middleRows(3 * s, 3) = Ys;
    Wp.middleRows(3 * s, 3) = Yp;
  }
  auto rank = [](const Eigen::MatrixXd& W) {
    Eigen::MatrixXd U = W;
    for (long j = 0; j < U.cols(); ++j)
      if (U.col(j).norm() > 0) U.col(j).normalize();
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(U);
    qr.setThreshold(1e-9);
    return static_cast<int>(qr.rank());
  };
  const std::vector<std::string> names = chain.parameter_names();
  // Planar links: drop the MY_i columns.
  std::vector<long> keep;
  for (long j = 0; j < Ws.cols(); ++j)
    if (names[static_cast<std::size_t>(j)].rfind("MY", 0) != 0) keep.push_back(j);
  Eigen::MatrixXd Wk(Ws.rows(), static_cast<long>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) Wk.col(static_cast<long>(k)) = Ws.col(keep[k]);
  EXPECT_EQ(rank(Wp), 9);
  EXPECT_EQ(rank(Wk), 9);  // the chain's base set with Table I's links: nine parameters
  Eigen::MatrixXd both(Ws.rows(), Wk.cols() + Wp.cols());
  both << Wk, Wp;
  EXPECT_EQ(rank(both), 9);  // and the same nine directions as the γ
  // With general links the chain adds exactly the three MY_iR.
  Eigen::MatrixXd all(Ws.rows(), Ws.cols() + Wp.cols());
  all << Ws, Wp;
  EXPECT_EQ(rank(Ws), 12);
  EXPECT_EQ(rank(all), 12);
  // Same predicted torques: Φ_planar = W_k T for a T, so every γ has a β.
  const Eigen::MatrixXd T = Wk.colPivHouseholderQr().solve(Wp);
  EXPECT_LT((Wk * T - Wp).norm(), 1e-9 * Wp.norm());
}

TEST(BaseParameters, ThePandaHas43InertialBaseParameters) {
  // Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca (RA-L 2019) report 43
  // base inertial parameters for the Panda; with viscous friction per joint 50.
  const SpatialChain<double, 7> chain(panda_geometry(), random_parameters<7>(23));
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(7, -M_PI), hi = -lo;
  const hosmo::BaseParameters b = hosmo::base_parameters(chain, lo, hi, 2.0, 5.0, 300);
  EXPECT_EQ(b.rank, 50);
  expect_base_parameters_reproduce_the_torques(chain, b);
}

// Any independent set of the regressor's columns that spans it is a base
// set (base_parameters_with): exchanging a base parameter for a column
// folded into it keeps one, with the same torques; a set that is not
// independent, or misses a direction, is refused.
TEST(BaseParameters, AnotherIndependentSetOfThePandaIsABaseSetWithTheSameTorques) {
  const SpatialChain<double, 7> chain(panda_geometry(), random_parameters<7>(23));
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(7, -M_PI), hi = -lo;
  const Eigen::MatrixXd W = hosmo::stacked_regressor(chain, lo, hi, 2.0, 5.0, 300, 1);
  const auto names = chain.parameter_names();
  const hosmo::BaseParameters a = hosmo::base_parameters_from(W, names);
  ASSERT_EQ(a.rank, 50);
  // The same selection gives the same base set (a second derivation of P).
  const hosmo::BaseParameters same = hosmo::base_parameters_with(W, names, a.independent);
  EXPECT_EQ(same.names, a.names);
  EXPECT_LT((same.combination - a.combination).cwiseAbs().maxCoeff(), 1e-9);
  // Exchange every base parameter that has a folded column with that column.
  int exchanged = 0;
  std::vector<int> other = a.independent;
  for (int i = 0; i < a.rank; ++i) {
    for (long j = 0; j < a.combination.cols(); ++j) {
      const bool free = std::find(other.begin(), other.end(), j) == other.end();
      if (free && j != a.independent[static_cast<std::size_t>(i)] &&
          std::abs(a.combination(i, j)) > 0.1) {
        std::vector<int> trial = other;
        trial[static_cast<std::size_t>(i)] = static_cast<int>(j);
        try {
          (void)hosmo::base_parameters_with(W, names, trial);
          other = trial;
          ++exchanged;
        } catch (const hosmo::InputError&) {
        }
        break;
      }
    }
  }
  EXPECT_GE(exchanged, 10);
  const hosmo::BaseParameters b = hosmo::base_parameters_with(W, names, other);
  EXPECT_EQ(b.rank, 50);
  EXPECT_NE(b.names, a.names);
  expect_base_parameters_reproduce_the_torques(chain, b);
  // β_b of a θ gives the torques of β_a of the same θ (W₁ᵃ Pᵃ θ = W₁ᵇ Pᵇ θ).
  const Eigen::VectorXd theta = chain.parameters().to_theta(chain.extras());
  EXPECT_LT((W * a.embed(a.combination * theta) - W * b.embed(b.combination * theta)).norm(),
            1e-8 * (W * theta).norm());
  // Not a base set: one parameter too few, or two that are dependent.
  std::vector<int> short_set(a.independent.begin(), a.independent.end() - 1);
  EXPECT_THROW((void)hosmo::base_parameters_with(W, names, short_set), hosmo::InputError);
  std::vector<int> twice = a.independent;
  twice[1] = twice[0];
  EXPECT_THROW((void)hosmo::base_parameters_with(W, names, twice), hosmo::InputError);
  // XX1 has no effect at all (link 1 turns about its z axis: only ZZ1 acts).
  std::vector<int> dependent = a.independent;
  const int xx1 = static_cast<int>(std::find(names.begin(), names.end(), "XX1") - names.begin());
  dependent[0] = xx1;
  EXPECT_THROW((void)hosmo::base_parameters_with(W, names, dependent), hosmo::InputError);
}

TEST(SpatialChain, InertiaRateIsTheDerivativeOfBAlongTheVelocity) {
  const SpatialChain<double, 7> chain(panda_geometry(), random_parameters<7>(31));
  using Vec = SpatialChain<double, 7>::Vec;
  using Mat = SpatialChain<double, 7>::Mat;
  const double h = 1e-6;
  for (std::uint32_t s = 0; s < 5; ++s) {
    const Vec q = random_vector<7>(80 + s, M_PI), dq = random_vector<7>(90 + s, 2.0);
    Mat B, Bdot;
    Vec n;
    chain.inertia_bias_and_rate(q, dq, B, n, Bdot);
    const Mat numeric = (chain.inertia(q + h * dq) - chain.inertia(q - h * dq)) / (2 * h);
    EXPECT_LT((Bdot - numeric).norm(), 1e-7 * (1 + numeric.norm()));
    EXPECT_LT((B - chain.inertia(q)).norm(), 1e-14 * B.norm());
    EXPECT_LT((n - chain.bias(q, dq)).norm(), 1e-12 * (1 + n.norm()));
  }
}

// The unchanged momentum observer on a 7-joint spatial arm: a Panda-DH chain
// follows a moving reference under computed torque, and a 5 N·m fault on
// joint 4 from t = 0.6 s appears in its residual, and on no other joint.
TEST(SpatialChain, TheMomentumObserverRunsOnASevenJointChain) {
  using Chain = SpatialChain<double, 7>;
  using Vec = Chain::Vec;
  auto p = random_parameters<7>(41);
  p.coulomb.setZero();
  const Chain chain(panda_geometry(), p);
  const double h = 0.001;
  hosmo::MomentumObserverFor<Chain> obs(chain, Vec::Constant(80.0), h);
  Vec q = Vec::Constant(0.3), dq = Vec::Zero();
  obs.reset(q);
  double worst_quiet = 0, worst_cross = 0;
  Vec r_end = Vec::Zero();
  for (int k = 0; k <= 1200; ++k) {
    const double t = k * h;
    Vec qr, dqr, ddqr;
    for (int i = 0; i < 7; ++i) {
      const double w = 2.0 + 0.3 * i;
      qr(i) = 0.3 + 0.4 * std::sin(w * t);
      dqr(i) = 0.4 * w * std::cos(w * t);
      ddqr(i) = -0.4 * w * w * std::sin(w * t);
    }
    const Vec acc = ddqr + 40.0 * (dqr - dq) + 400.0 * (qr - q);
    const Vec tau = chain.inertia(q) * acc + chain.bias(q, dq);
    obs.step(q, tau);
    const Vec& r = obs.residual();
    if (t > 0.2 && t < 0.6) worst_quiet = std::max(worst_quiet, r.cwiseAbs().maxCoeff());
    if (t > 0.8) {
      Vec others = r;
      others(3) = 0;
      worst_cross = std::max(worst_cross, others.cwiseAbs().maxCoeff());
      r_end = r;
    }
    Vec fault = Vec::Zero();
    if (t >= 0.6) fault(3) = 5.0;
    // RK4 over the period, torque held.
    auto f = [&](const Vec& qq, const Vec& vv) {
      return chain.forward_dynamics(qq, vv, tau + fault);
    };
    const Vec k1v = f(q, dq), k1q = dq;
    const Vec k2v = f(q + 0.5 * h * k1q, dq + 0.5 * h * k1v), k2q = dq + 0.5 * h * k1v;
    const Vec k3v = f(q + 0.5 * h * k2q, dq + 0.5 * h * k2v), k3q = dq + 0.5 * h * k2v;
    const Vec k4v = f(q + h * k3q, dq + h * k3v), k4q = dq + h * k3v;
    q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    dq += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  EXPECT_LT(worst_quiet, 0.25) << "fault-free residual while moving";
  EXPECT_NEAR(r_end(3), 5.0, 0.25);
  EXPECT_LT(worst_cross, 0.25);
}

}  // namespace
