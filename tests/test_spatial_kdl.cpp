/// @file
/// The spatial chain against Orocos KDL (Debian liborocos-kdl-dev), the
/// independent oracle of the brief: a Panda-like 7-joint chain in modified
/// DH with random inertias, built as a KDL::Chain (segment inertias in each
/// segment's tip frame), compared on inverse dynamics (ChainIdSolver_RNE),
/// B (ChainDynParam::JntToMass), C q̇ (JntToCoriolis) and g (JntToGravity).
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <random>

#include "hosmo/core/spatial_chain.hpp"
#include "spatial_fixtures.hpp"

namespace {

using hosmo::SpatialChain;
constexpr int N = 7;
using Chain = SpatialChain<double, N>;

struct Fixture {
  hosmo::ChainGeometry<N> geo;
  hosmo::ChainParameters<double, N> params;
  KDL::Chain kdl;
};

KDL::Frame alpha_a(double alpha, double a) {
  return KDL::Frame(KDL::Rotation::RotX(alpha)) * KDL::Frame(KDL::Vector(a, 0, 0));
}

Fixture make(std::uint32_t seed) {
  Fixture f;
  const double* a = hosmo::test::kPandaA;
  const double* d = hosmo::test::kPandaD;
  const double* al = hosmo::test::kPandaAlpha;
  std::mt19937 gen(seed);
  f.geo = hosmo::test::panda_geometry();
  f.geo.gravity = Eigen::Vector3d(0, 0, -9.81);
  f.kdl.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), alpha_a(al[0], a[0])));
  for (int i = 0; i < N; ++i) {
    const hosmo::test::RandomLink l = hosmo::test::random_link(gen);
    const double m = l.mass;
    const Eigen::Vector3d& c = l.com;
    const Eigen::Matrix3d& Ic = l.inertia_com;
    f.params.links[static_cast<std::size_t>(i)] = hosmo::LinkParameters<double>::from_com(m, c, Ic);
    // KDL: the segment's tip frame is frame i followed by the next joint's
    // fixed Rx(α) Tx(a), and its inertia is expressed in that tip frame.
    const KDL::Frame next = i + 1 < N ? alpha_a(al[i + 1], a[i + 1]) : KDL::Frame::Identity();
    const KDL::RigidBodyInertia in_link(
        m, KDL::Vector(c.x(), c.y(), c.z()),
        KDL::RotationalInertia(Ic(0, 0), Ic(1, 1), Ic(2, 2), Ic(0, 1), Ic(0, 2), Ic(1, 2)));
    f.kdl.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                  KDL::Frame(KDL::Vector(0, 0, d[i])) * next,
                                  next.Inverse() * in_link));
  }
  return f;
}

KDL::JntArray jnt(const Chain::Vec& v) {
  KDL::JntArray j(N);
  for (int i = 0; i < N; ++i) j(static_cast<unsigned>(i)) = v(i);
  return j;
}

Chain::Vec vec(const KDL::JntArray& j) {
  Chain::Vec v;
  for (int i = 0; i < N; ++i) v(i) = j(static_cast<unsigned>(i));
  return v;
}

TEST(SpatialChainKdl, InverseDynamicsInertiaCoriolisAndGravityMatchKdl) {
  for (std::uint32_t s = 0; s < 5; ++s) {
    const Fixture f = make(s);
    const Chain chain(f.geo, f.params);
    KDL::ChainIdSolver_RNE rne(f.kdl, KDL::Vector(0, 0, -9.81));
    KDL::ChainDynParam dyn(f.kdl, KDL::Vector(0, 0, -9.81));
    std::mt19937 gen(100 + s);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Chain::Vec q, dq, ddq;
    for (int i = 0; i < N; ++i) q(i) = M_PI * u(gen), dq(i) = 2 * u(gen), ddq(i) = 5 * u(gen);
    KDL::JntArray tau(N), g(N), cor(N);
    KDL::Wrenches none(f.kdl.getNrOfSegments(), KDL::Wrench::Zero());
    ASSERT_GE(rne.CartToJnt(jnt(q), jnt(dq), jnt(ddq), none, tau), 0);
    const Chain::Vec t = chain.inverse_dynamics(q, dq, ddq);
    EXPECT_LT((t - vec(tau)).norm(), 1e-9 * (1 + t.norm()))
        << t.transpose() << "\n vs KDL " << vec(tau).transpose();
    KDL::JntSpaceInertiaMatrix M(N);
    ASSERT_GE(dyn.JntToMass(jnt(q), M), 0);
    const Chain::Mat B = chain.inertia(q);
    EXPECT_LT((B - M.data).norm(), 1e-9 * B.norm()) << B << "\n vs KDL\n" << M.data;
    ASSERT_GE(dyn.JntToGravity(jnt(q), g), 0);
    EXPECT_LT((chain.gravity(q) - vec(g)).norm(), 1e-9 * (1 + vec(g).norm()));
    ASSERT_GE(dyn.JntToCoriolis(jnt(q), jnt(dq), cor), 0);
    const Chain::Vec cq = chain.bias(q, dq) - chain.gravity(q);
    EXPECT_LT((cq - vec(cor)).norm(), 1e-9 * (1 + cq.norm()));
  }
}

}  // namespace
