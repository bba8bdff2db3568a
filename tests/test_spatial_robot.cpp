/// @file
/// Spatial robot files (modified DH, classic DH, URDF), their model on base
/// parameters, and identification of a 7-joint arm on simulated data.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "hosmo/core/error.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/core/spatial_model.hpp"
#include "hosmo/ident/excitation.hpp"
#include "hosmo/ident/identify.hpp"
#include "hosmo/ident/physical.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/model.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"
#include "hosmo/tune/communicator.hpp"
#include "hosmo/tune/run_set.hpp"
#include "hosmo/tune/thread_pool.hpp"
#include "numerics.hpp"

namespace {

using hosmo::RobotDescription;
namespace fs = std::filesystem;

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

template <int N>
Eigen::Matrix<double, N, 1> random_vector(std::uint32_t seed, double scale) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = u(gen);
  return v;
}

TEST(SpatialRobot, PandaFromDhAndFromUrdfIsTheSameModel) {
  const RobotDescription dh = hosmo::load_robot(config("configs/robots/franka_panda.yaml"));
  const RobotDescription urdf = hosmo::load_robot(config("configs/robots/franka_panda_urdf.yaml"));
  ASSERT_TRUE(dh.is_spatial());
  ASSERT_TRUE(urdf.is_spatial());
  EXPECT_EQ(dh.joints, 7);
  EXPECT_EQ(dh.spatial->kinematics, "modified_dh");
  EXPECT_EQ(urdf.spatial->kinematics, "urdf");
  // The URDF's <limit> elements are the DH file's limits.
  EXPECT_EQ(urdf.torque_limits, dh.torque_limits);
  EXPECT_LT((urdf.spatial->velocity_limits - dh.spatial->velocity_limits).norm(), 1e-12);
  EXPECT_LT((urdf.spatial->position_min - dh.spatial->position_min).norm(), 1e-12);
  EXPECT_LT((urdf.spatial->position_max - dh.spatial->position_max).norm(), 1e-12);
  // 43 inertial base parameters plus 7 viscous frictions (see docs/model.md).
  EXPECT_EQ(dh.parameters.size(), 50);
  EXPECT_EQ(dh.parameter_names, urdf.parameter_names);
  // Each joint count is tested in its own lambda's `if constexpr`, so that
  // the branch for 7 is discarded for the other instantiations (clang
  // checks a branch whose condition does not depend on its own lambda).
  hosmo::with_model(dh, [&](const auto& a) {
    using A = std::decay_t<decltype(a)>;
    if constexpr (A::kJoints == 7) {
      hosmo::with_model(urdf, [&](const auto& b) {
        using B = std::decay_t<decltype(b)>;
        if constexpr (B::kJoints == 7) {
          using Vec = typename A::Vec;
          for (std::uint32_t s = 0; s < 20; ++s) {
            const Vec q = random_vector<7>(s, M_PI), dq = random_vector<7>(50 + s, 2.0),
                      ddq = random_vector<7>(100 + s, 5.0);
            const Vec ta = a.inverse_dynamics(q, dq, ddq), tb = b.inverse_dynamics(q, dq, ddq);
            EXPECT_LT((ta - tb).norm(), 1e-10 * (1 + ta.norm()));
            EXPECT_LT((a.inertia(q) - b.inertia(q)).norm(), 1e-12);
            Eigen::Matrix3d Ra, Rb;
            Eigen::Vector3d pa, pb;
            a.full().flange(q, Ra, pa);
            b.full().flange(q, Rb, pb);
            EXPECT_LT((pa - pb).norm(), 1e-12);
            EXPECT_LT((Ra - Rb).norm(), 1e-12);
          }
        } else {
          ADD_FAILURE() << "the Panda from its URDF has 7 joints";
        }
      });
    } else {
      ADD_FAILURE() << "the Panda from its DH table has 7 joints";
    }
  });
}

TEST(SpatialRobot, BaseParametersGiveTheTorquesOfTheNominalStandardSet) {
  const RobotDescription r = hosmo::load_robot(config("configs/robots/franka_panda.yaml"));
  constexpr int N = 7;
  const auto& s = *r.spatial;
  const hosmo::SpatialChain<double, N> standard(
      hosmo::chain_geometry<N>(s, r.coulomb_velocity),
      hosmo::ChainParameters<double, N>::from_theta(hosmo::select_standard(N, s.standard, r.extras),
                                                    r.extras),
      r.extras);
  const auto reduced = hosmo::ModelFactory<hosmo::SpatialModel<double, N>>::make(r);
  for (std::uint32_t k = 0; k < 20; ++k) {
    const Eigen::Matrix<double, N, 1> q = random_vector<N>(k, M_PI),
                                      dq = random_vector<N>(30 + k, 2.0),
                                      ddq = random_vector<N>(60 + k, 5.0);
    const auto e = standard.inverse_dynamics(q, dq, ddq);
    EXPECT_LT((reduced.inverse_dynamics(q, dq, ddq) - e).norm(), 1e-9 * (1 + e.norm()));
    // and Φ₁ β is the same torque
    hosmo::SpatialModel<double, N>::Regressor Phi;
    reduced.regressor(q, dq, ddq, Phi);
    EXPECT_EQ(Phi.cols(), 50);
    EXPECT_LT((Phi * r.parameters - e).norm(), 1e-9 * (1 + e.norm()));
  }
  // A 7-joint B(q) of the nominal Panda is positive definite.
  EXPECT_GT(hosmo::min_inertia_eigenvalue(r, r.parameters), 0.0);
}

// A second kinematics written from the classic DH definition: the pose of
// every classic link frame, T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(α_i).
TEST(SpatialRobot, Ur5eClassicDhGravityIsTheGradientOfItsPotentialEnergy) {
  const RobotDescription r = hosmo::load_robot(config("configs/robots/ur5e.yaml"));
  ASSERT_EQ(r.joints, 6);
  EXPECT_EQ(r.spatial->kinematics, "classic_dh");
  const double a[] = {0, -0.425, -0.3922, 0, 0, 0}, d[] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double al[] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  const double m[] = {3.761, 8.058, 2.846, 1.37, 1.3, 0.365};
  const Eigen::Vector3d c[] = {{0, -0.02561, 0.00193}, {0.2125, 0, 0.11336}, {0.15, 0.0, 0.0265},
                               {0, -0.0018, 0.01634},  {0, 0.0018, 0.01634}, {0, 0, -0.001159}};
  using Vec = Eigen::Matrix<double, 6, 1>;
  auto poses = [&](const Vec& q, std::array<Eigen::Isometry3d, 6>& T) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 6; ++i) {
      X = X * Eigen::AngleAxisd(q(i), Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]) *
          Eigen::Translation3d(a[i], 0, 0) * Eigen::AngleAxisd(al[i], Eigen::Vector3d::UnitX());
      T[static_cast<std::size_t>(i)] = X;
    }
  };
  auto potential = [&](const Vec& q) {
    std::array<Eigen::Isometry3d, 6> T;
    poses(q, T);
    double U = 0;
    for (int i = 0; i < 6; ++i) U += m[i] * 9.81 * (T[static_cast<std::size_t>(i)] * c[i]).z();
    return U;
  };
  const auto model = hosmo::ModelFactory<hosmo::SpatialModel<double, 6>>::make(r);
  for (std::uint32_t s = 0; s < 10; ++s) {
    const Vec q = random_vector<6>(s, M_PI);
    Vec grad;
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k)
      grad(k) = (potential(q + h * Vec::Unit(k)) - potential(q - h * Vec::Unit(k))) / (2 * h);
    const Vec g = model.bias(q, Vec::Zero());
    EXPECT_LT((g - grad).norm(), 1e-6 * (1 + grad.norm())) << g.transpose() << "\n"
                                                           << grad.transpose();
    std::array<Eigen::Isometry3d, 6> T;
    poses(q, T);
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    model.full().flange(q, R, p);
    EXPECT_LT((p - T[5].translation()).norm(), 1e-12);
    EXPECT_LT((R - T[5].linear()).norm(), 1e-12);
  }
}

class BadSpatialFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hosmo_spatial_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    fs::copy_file(config("configs/robots/urdf/franka_panda.urdf"), dir_ / "panda.urdf",
                  fs::copy_options::overwrite_existing);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// The message of the InputError that loading `text` throws ("" if none).
  std::string error_of(const std::string& text) {
    const fs::path f = dir_ / "robot.yaml";
    std::ofstream(f) << text;
    try {
      hosmo::load_robot(f.string());
    } catch (const hosmo::InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

const char* kUrdfHead =
    "format: hosmo-robot/1\njoints: 7\nkinematics:\n  urdf: panda.urdf\n  tip_link: panda_link8\n";

TEST_F(BadSpatialFile, EveryRuleNamesItsField) {
  EXPECT_EQ(error_of(kUrdfHead), "");  // the good one loads
  EXPECT_NE(error_of(std::string(kUrdfHead) + "lengths: [1, 1, 1, 1, 1, 1, 1]\n").find("lengths"),
            std::string::npos);
  EXPECT_NE(error_of("format: hosmo-robot/1\njoints: 6\nkinematics:\n  urdf: panda.urdf\n"
                     "  tip_link: panda_link8\n")
                .find("7 moving joints"),
            std::string::npos);
  EXPECT_NE(error_of("format: hosmo-robot/1\njoints: 7\nkinematics:\n  urdf: panda.urdf\n"
                     "  tip_link: hand\n")
                .find("no link 'hand'"),
            std::string::npos);
  EXPECT_NE(error_of("format: hosmo-robot/1\njoints: 7\nkinematics:\n  urdf: missing.urdf\n"
                     "  tip_link: panda_link8\n")
                .find("kinematics.urdf"),
            std::string::npos);
  EXPECT_NE(error_of("format: hosmo-robot/1\njoints: 8\nkinematics:\n  urdf: panda.urdf\n"
                     "  tip_link: panda_link8\n")
                .find("between 2 and 7"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kUrdfHead) + "  dh: modified\n").find("exactly one of"),
            std::string::npos);
  EXPECT_NE(error_of("format: hosmo-robot/1\njoints: 2\nkinematics:\n  dh: sideways\n"
                     "  table: [{a: 0}, {a: 1}]\nlinks: [{mass: 1}, {mass: 1}]\n")
                .find("'modified' (Craig) or 'classic'"),
            std::string::npos);
  EXPECT_NE(error_of("format: hosmo-robot/1\njoints: 2\nkinematics:\n  dh: modified\n"
                     "  table: [{a: 0}, {a: 1}]\n"
                     "links: [{mass: 1, inertia: [1, 0, 0, 0.1, 0, 0.1]}, {mass: 1}]\n")
                .find("triangle inequality"),
            std::string::npos);
  std::ofstream(dir_ / "broken.urdf") << "<robot name='x'><link name='a'/><joint name='j' "
                                         "type='revolute'><parent link='a'/></joint></robot>";
  EXPECT_NE(error_of("format: hosmo-robot/1\njoints: 2\nkinematics:\n  urdf: broken.urdf\n"
                     "  tip_link: a\n")
                .find("not a valid URDF"),
            std::string::npos);
}

// urdfdom reads "nan" in some attributes as a number, and on a mass it
// cannot read it logs an error and leaves the mass at zero: each bad value
// of the bundled Panda URDF, put in one at a time, is an error naming it.
TEST_F(BadSpatialFile, EveryUrdfValueIsChecked) {
  const std::string good = hosmo::read_input_file(config("configs/robots/urdf/franka_panda.urdf"));
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"<mass value=\"0.646926\"/>", "<mass value=\"nan\"/>", "mass [nan] is not a float"},
      {"<mass value=\"0.646926\"/>", "<mass value=\"1e999\"/>", "mass [1e999] is not a float"},
      {"<mass value=\"0.646926\"/>", "<mass value=\"-1\"/>",
       "link 'panda_link2': its <mass> must be a finite, non-negative number"},
      {"ixx=\"0.007962\"", "ixx=\"-0.5\"", "link 'panda_link2': its <inertia> about the centre"},
      {"ixx=\"0.007962\"", "ixx=\"inf\"", "ixx is not a valid double"},
      {"lower=\"-1.7628\"", "lower=\"2\"", "joint 'panda_joint2': its <limit> lower and upper"},
      {"effort=\"87\" velocity=\"2.175\"/>\n  </joint>\n  <link name=\"panda_link2\">",
       "effort=\"-87\" velocity=\"2.175\"/>\n  </joint>\n  <link name=\"panda_link2\">",
       "joint 'panda_joint1': its <limit> velocity and effort must be finite and non-negative"},
  };
  for (const Case& c : cases) {
    const std::size_t at = good.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    std::string bad = good;
    bad.replace(at, c.from.size(), c.to);
    std::ofstream(dir_ / "panda.urdf") << bad;
    EXPECT_NE(error_of(kUrdfHead).find(c.expect), std::string::npos)
        << c.to << ": " << error_of(kUrdfHead);
  }
  // Joint 3's parent made link 3, its own child: urdfdom builds the tree,
  // and the walk from the tip up its parents used to run for ever.
  std::ofstream(dir_ / "panda.urdf") << [&] {
    std::string loop = good;
    const std::string from = "<parent link=\"panda_link2\"/>";
    loop.replace(loop.find(from), from.size(), "<parent link=\"panda_link3\"/>");
    return loop;
  }();
  EXPECT_NE(error_of(kUrdfHead).find("form a loop"), std::string::npos) << error_of(kUrdfHead);
  std::ofstream(dir_ / "panda.urdf") << good;
  EXPECT_EQ(error_of(kUrdfHead), "");
}

TEST_F(BadSpatialFile, AUrdfThatCannotBeReadIsNamedWithTheSystemsReason) {
  // A regular file whose read fails (/proc/self/mem at offset 0): before,
  // its empty text went to urdfdom, which called it "not a valid URDF".
  const std::string e = error_of(
      "format: hosmo-robot/1\njoints: 7\nkinematics:\n  urdf: /proc/self/mem\n  tip_link: x\n");
  EXPECT_NE(e.find("/proc/self/mem: cannot read the file: Input/output error"), std::string::npos)
      << e;
  EXPECT_EQ(e.find("not a valid URDF"), std::string::npos) << e;
}

// tinyxml 2.6 (urdfdom's parser) steps over a character by its lead byte
// alone, so a lead byte near the end sent it past the buffer (fuzz_urdf
// found a heap overflow with a Panda URDF cut inside a run of 0xC2 bytes).
// hosmo reads a URDF as UTF-8 and refuses, with its line and byte, what is
// not; well-formed UTF-8 text in a comment or a name still loads.
TEST_F(BadSpatialFile, AUrdfThatIsNotUtf8IsRefusedWithItsLineAndByte) {
  const std::string good = hosmo::read_input_file(config("configs/robots/urdf/franka_panda.urdf"));
  const std::size_t joint2 = good.find("<joint name=\"panda_joint2\"");
  ASSERT_NE(joint2, std::string::npos);
  const long line2 = 1 + static_cast<long>(std::count(good.begin(), good.begin() + joint2, '\n'));
  const std::string where = (dir_ / "panda.urdf").string() + ":" + std::to_string(line2) + ": ";
  struct Case {
    std::string bad, expect;
  };
  const std::string head = good.substr(0, joint2);
  const std::vector<Case> cases = {
      // The fuzzer's input: the text ends in a lead byte.
      {head + "<joint name=\"\xC2\xA0\"\xC2",
       where +
           "not a valid URDF: the file ends inside a UTF-8 character (its first byte, 0xC2, "
           "at offset " +
           std::to_string(joint2 + 16) + ")"},
      {head + "<joint \xE2\x82",
       "the file ends inside a UTF-8 character (its first byte, 0xE2, at offset " +
           std::to_string(joint2 + 7) + ")"},
      {head + "<!-- M\xFCller -->" + good.substr(joint2),  // Latin-1, not UTF-8
       where + "not a valid URDF: the byte at offset " + std::to_string(joint2 + 6) +
           " (0xFC) is not part of a UTF-8 character"},
      {head + "<!-- \xC0\x80 -->" + good.substr(joint2),  // an overlong NUL
       "the byte at offset " + std::to_string(joint2 + 5) +
           " (0xC0) is not part of a UTF-8 character"},
      {head + "<!-- \xED\xA0\x80 -->" + good.substr(joint2),  // a surrogate
       "(0xED) is not part of a UTF-8 character"},
      {head + "<!-- \xF4\x90\x80\x80 -->" + good.substr(joint2),  // above U+10FFFF
       "(0xF4) is not part of a UTF-8 character"},
      {head + std::string(1, '\0') + good.substr(joint2),
       where + "not a valid URDF: the byte at offset " + std::to_string(joint2) + " is NUL"},
  };
  for (const Case& c : cases) {
    std::ofstream(dir_ / "panda.urdf", std::ios::binary) << c.bad;
    const std::string e = error_of(kUrdfHead);
    EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    EXPECT_NE(e.find("save the file as UTF-8"), std::string::npos) << e;
  }
  // Two-, three- and four-byte characters (ü, €, 𝜃) are text like any other.
  std::ofstream(dir_ / "panda.urdf", std::ios::binary)
      << head + "<!-- M\xC3\xBCller, 5 \xE2\x82\xAC, \xF0\x9D\x9C\x83 -->" + good.substr(joint2);
  EXPECT_EQ(error_of(kUrdfHead), "");
}

/// A 20 s Panda excitation as the ML tests log it: five harmonics per joint
/// of amplitude ±0.25 (coefficients from `gen`), computed torque, no
/// Coulomb friction or offset, torque noise of variance 0.01 N²m².
hosmo::Scenario panda_excitation(const RobotDescription& robot, std::uint64_t seed,
                                 std::mt19937& gen) {
  constexpr int N = 7;
  hosmo::Scenario sc;
  sc.robot = robot;
  sc.duration = 20;
  sc.seed = seed;
  sc.trajectory.base_frequency = 0.1;
  sc.trajectory.q0 = Eigen::VectorXd::Zero(N);
  sc.trajectory.q0(3) = -1.6;
  sc.trajectory.q0(5) = 1.6;
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  sc.trajectory.a = Eigen::MatrixXd(N, 5);
  sc.trajectory.b = Eigen::MatrixXd(N, 5);
  for (int i = 0; i < N; ++i)
    for (int l = 0; l < 5; ++l) sc.trajectory.a(i, l) = u(gen), sc.trajectory.b(i, l) = u(gen);
  sc.controller.kp = Eigen::VectorXd::Constant(N, 400);
  sc.controller.kd = Eigen::VectorXd::Constant(N, 40);
  sc.plant.coulomb = Eigen::VectorXd::Zero(N);
  sc.plant.initial_offset = Eigen::VectorXd::Zero(N);
  sc.sensors.torque_noise_variance = 0.01;
  sc.sensors.torque_noise_site = hosmo::SensorSpec::NoiseSite::measurement;
  return sc;
}

// Identification of a 7-joint arm on base parameters: a simulated Panda
// excitation with torque noise, ML with covariance, at least 90 % of the
// base parameters within 3σ of the truth, and a model file that reads back
// to the same predictions.
TEST(SpatialIdentification, RecoversThePandaBaseParametersWithCalibratedCovariance) {
  constexpr int N = 7;
  std::mt19937 gen(7);
  const hosmo::Scenario sc =
      panda_excitation(hosmo::load_robot(config("configs/robots/franka_panda.yaml")), 42, gen);
  const hosmo::SimulationResult r = hosmo::simulate(sc);
  hosmo::JointLog log;
  log.source = "panda.csv";
  log.t = r.t, log.q = r.q, log.tau = r.tau;
  hosmo::IdentifyOptions o;
  const hosmo::IdentifySummary s = hosmo::identify(sc.robot, {{log, "panda.csv", "x"}}, {}, o);
  const hosmo::ModelFile& m = s.model;
  ASSERT_EQ(m.values.size(), 50);
  EXPECT_EQ(m.names, sc.robot.parameter_names);
  const Eigen::VectorXd truth = sc.robot.parameters;
  int within = 0;
  for (int i = 0; i < 50; ++i)
    within += std::abs(m.values(i) - truth(i)) <= 3 * std::sqrt(m.covariance(i, i));
  EXPECT_GE(within, 45) << "of 50 within 3σ";
  EXPECT_LT(m.fit[0].relative_error_total, 0.05);

  // model.yaml round trip: the base set and the kinematics come back.
  const fs::path f = fs::temp_directory_path() / ("hosmo_panda_" + std::to_string(::getpid()));
  hosmo::save_model(f.string(), m, {});
  const hosmo::ModelFile back = hosmo::load_model(f.string());
  // A base section whose P is not the one these frames give is refused,
  // naming the entry: one folded coefficient 1 % off.
  {
    hosmo::ModelFile bad = m;
    auto edited = std::make_shared<hosmo::BaseParameters>(*m.base);
    long row = -1, col = -1;
    for (long i = 0; i < edited->rank && row < 0; ++i)
      for (long j = 0; j < edited->combination.cols() && row < 0; ++j)
        if (std::find(edited->independent.begin(), edited->independent.end(), j) ==
                edited->independent.end() &&
            std::abs(edited->combination(i, j)) > 0.05)
          row = i, col = j;
    ASSERT_GE(row, 0);
    edited->combination(row, col) *= 1.01;
    bad.base = edited;
    hosmo::save_model(f.string(), bad, {});
    try {
      (void)hosmo::load_model(f.string());
      ADD_FAILURE() << "an edited base combination was read";
    } catch (const hosmo::InputError& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("combination"), std::string::npos) << w;
      EXPECT_NE(w.find("row " + std::to_string(row + 1)), std::string::npos) << w;
      EXPECT_NE(w.find("must be those of this robot"), std::string::npos) << w;
    }
  }
  fs::remove(f);
  ASSERT_TRUE(back.robot.is_spatial());
  ASSERT_TRUE(back.robot.base != nullptr);
  EXPECT_EQ(back.names, m.names);
  EXPECT_EQ(back.robot.base->independent, m.robot.base->independent);
  const RobotDescription a = m.identified_robot(), b = back.identified_robot();
  hosmo::with_model(a, [&](const auto& ma) {
    hosmo::with_model(b, [&](const auto& mb) {
      using A = std::decay_t<decltype(ma)>;
      if constexpr (A::kJoints == N && std::is_same_v<A, std::decay_t<decltype(mb)>>) {
        const typename A::Vec q = random_vector<N>(1, 2.0), dq = random_vector<N>(2, 1.0),
                              ddq = random_vector<N>(3, 3.0);
        const auto ta = ma.inverse_dynamics(q, dq, ddq);
        EXPECT_LT((ta - mb.inverse_dynamics(q, dq, ddq)).norm(), 1e-9 * (1 + ta.norm()));
      } else {
        ADD_FAILURE() << "the read-back model is not the same 7-joint spatial model";
      }
    });
  });
}

// The bundled KUKA iiwa 14 excitation (configs/scenarios/iiwa_excitation.yaml:
// a plant 5 % off the robot file's nominal links, Coulomb friction the file
// lacks, torque noise of 0.2 N·m): with Coulomb columns, at least 90 % of
// the 57 parameters are within 3σ of the simulated plant's.  The first 10 s
// period of the motion, to keep the sanitizer run short.  The wrist's
// friction is stiff against its inertia (no armature in the URDF): before
// the simulator added RK4 sub-steps for it, fc7 came out 0.09 ± 0.01 N·m
// against the plant's 0.3 (49 of 57 within 3σ).
TEST(SpatialIdentification, RecoversTheKukaIiwa14FromItsBundledExcitation) {
  hosmo::Scenario sc = hosmo::load_scenario(config("configs/scenarios/iiwa_excitation.yaml"));
  ASSERT_EQ(sc.robot.joints, 7);
  sc.duration = 10;
  const hosmo::SimulationResult r = hosmo::simulate(sc);
  hosmo::JointLog log;
  log.source = "iiwa.csv";
  log.t = r.t, log.q = r.q, log.tau = r.tau;
  hosmo::IdentifyOptions o;
  o.extras.coulomb = true;
  hosmo::apply_sensor_defaults(sc.robot, o.preprocess);  // measured torques: sampled
  EXPECT_FALSE(o.preprocess.torque_held);
  const hosmo::IdentifySummary s = hosmo::identify(sc.robot, {{log, "iiwa.csv", "x"}}, {}, o);
  const hosmo::ModelFile& m = s.model;
  ASSERT_EQ(m.values.size(), 57) << "43 base parameters, 7 viscous and 7 Coulomb frictions";
  Eigen::VectorXd truth(57);
  truth << r.plant_theta, sc.plant.coulomb;
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(m.names[static_cast<std::size_t>(50 + i)], "fc" + std::to_string(i + 1));
  int within = 0;
  for (int i = 0; i < 57; ++i)
    within += std::abs(m.values(i) - truth(i)) <= 3 * std::sqrt(m.covariance(i, i));
  EXPECT_GE(within, 52) << "of 57 within 3σ";
  EXPECT_LT(m.fit[0].relative_error_total, 0.05);
}

// A log as libfranka records it: stamps at about 1 kHz with jitter and
// dropped packets (gaps of 0.7 to 9 ms), measured dq, and measured torques
// with a constant sensor offset per joint.  The robot file's sensors set
// the preprocessing (sampled torques, logged dq), the log is resampled,
// and the offset extra recovers the offsets.
TEST(SpatialIdentification, ALibfrankaLogWithIrregularStampsAndTorqueOffsets) {
  hosmo::Scenario sc;
  sc.robot = hosmo::load_robot(config("configs/robots/franka_panda.yaml"));
  ASSERT_TRUE(sc.robot.measured_torque);
  ASSERT_TRUE(sc.robot.measured_velocity);
  constexpr int N = 7;
  sc.duration = 30;
  sc.seed = 43;
  sc.trajectory.base_frequency = 0.1;
  sc.trajectory.q0 = Eigen::VectorXd::Zero(N);
  sc.trajectory.q0(3) = -1.6;
  sc.trajectory.q0(5) = 1.6;
  std::mt19937 gen(9);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  sc.trajectory.a = Eigen::MatrixXd(N, 5);
  sc.trajectory.b = Eigen::MatrixXd(N, 5);
  for (int i = 0; i < N; ++i)
    for (int l = 0; l < 5; ++l) sc.trajectory.a(i, l) = u(gen), sc.trajectory.b(i, l) = u(gen);
  sc.controller.kp = Eigen::VectorXd::Constant(N, 400);
  sc.controller.kd = Eigen::VectorXd::Constant(N, 40);
  sc.plant.coulomb = Eigen::VectorXd::Zero(N);
  sc.plant.initial_offset = Eigen::VectorXd::Zero(N);
  sc.sensors.torque_noise_variance = 0.01;
  sc.sensors.torque_noise_site = hosmo::SensorSpec::NoiseSite::measurement;
  sc.log.velocities = true;
  const hosmo::SimulationResult r = hosmo::simulate(sc);
  Eigen::VectorXd offset(N);
  offset << 0.8, -0.5, 0.3, -0.4, 0.2, -0.1, 0.15;
  // Keep a sample with probability 0.85, and drop runs of 8 now and then.
  std::vector<long> keep;
  std::uniform_real_distribution<double> p(0, 1), jitter(-3e-4, 3e-4);
  for (long k = 0; k < r.t.size(); ++k) {
    if (p(gen) < 0.002) k += 8;
    if (k < r.t.size() && (k == 0 || p(gen) < 0.85)) keep.push_back(k);
  }
  hosmo::JointLog log;
  log.source = "franka.csv";
  const long m = static_cast<long>(keep.size());
  log.t.resize(m);
  log.q.resize(N, m);
  log.dq.resize(N, m);
  log.tau.resize(N, m);
  double max_gap = 0;
  for (long j = 0; j < m; ++j) {
    const long k = keep[static_cast<std::size_t>(j)];
    // the stamp is jittered; the sample is taken at the true instant
    log.t(j) = r.t(k) + (j > 0 && j + 1 < m ? jitter(gen) : 0.0);
    log.q.col(j) = r.q.col(k);
    log.dq.col(j) = r.dq.col(k);
    log.tau.col(j) = r.tau.col(k) + offset;
    if (j > 0) max_gap = std::max(max_gap, log.t(j) - log.t(j - 1));
  }
  ASSERT_GT(max_gap, 0.008);
  hosmo::IdentifyOptions o;
  o.extras.offset = true;
  hosmo::apply_sensor_defaults(sc.robot, o.preprocess);
  EXPECT_FALSE(o.preprocess.torque_held);
  EXPECT_TRUE(o.preprocess.use_logged_velocity);
  const hosmo::IdentifySummary s = hosmo::identify(sc.robot, {{log, "franka.csv", "x"}}, {}, o);
  const hosmo::ModelFile& mf = s.model;
  for (int i = 0; i < N; ++i) {
    const std::string name = "off" + std::to_string(i + 1);
    const auto it = std::find(mf.names.begin(), mf.names.end(), name);
    ASSERT_NE(it, mf.names.end()) << name << " is a base parameter of its own";
    const long at = it - mf.names.begin();
    EXPECT_NEAR(mf.values(at), offset(i), 4 * std::sqrt(mf.covariance(at, at)) + 0.02) << name;
  }
  EXPECT_LT(mf.fit[0].relative_error_total, 0.05);
}

// The bundled Panda fault run regenerates byte for byte (a 7-joint closed
// loop, irregular stamps and dropped samples included), and its stamps are
// those of a real 1 kHz loop: steps of 0.7 ms and more, gaps of 2 ms.
TEST(SpatialSimulation, RegeneratesTheBundledPandaRunWithLibfrankaStamps) {
  const hosmo::Scenario sc = hosmo::load_scenario(config("configs/scenarios/panda_faults.yaml"));
  const hosmo::SimulationResult r = hosmo::simulate(sc);
  const hosmo::CsvTable table =
      hosmo::simulation_table(r, sc.log, hosmo::simulation_comments(sc), sc.seed);
  const std::vector<double>& t = table.values[static_cast<std::size_t>(table.require("t"))];
  ASSERT_GT(t.size(), 10000u);
  EXPECT_LT(t.size(), 11500u);  // about 10 % of 12001 samples lost
  double lo = 1, hi = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    lo = std::min(lo, t[k] - t[k - 1]);
    hi = std::max(hi, t[k] - t[k - 1]);
  }
  EXPECT_GT(lo, 0.0004);
  EXPECT_LT(lo, 0.0009);
  EXPECT_GT(hi, 0.0025);
  // A dropped sample takes its row with it: the kept rows are the simulation's.
  const std::vector<double>& q3 = table.values[static_cast<std::size_t>(table.require("q3"))];
  const long k = std::lround(t[5000] / sc.robot.sample_time);
  EXPECT_EQ(q3[5000], r.q(2, k));
  // The bundled file's bytes, on the numerics it was made with.
  if (const std::string why = hosmo::test::other_numerics(hosmo::numerics_fingerprint());
      !why.empty())
    GTEST_SKIP() << why;
  const std::string text = hosmo::format_csv(table);
  const std::string bundled = hosmo::read_input_file(config("datasets/panda/faults.csv"));
  ASSERT_EQ(text.size(), bundled.size());
  EXPECT_TRUE(text == bundled) << "regenerated log differs from the bundled one";
}

// The bundled iiwa fault run (configs/scenarios/iiwa_faults.yaml) keeps the
// arm inside KUKA's joint ranges and speeds while its faults act: its last
// link has 0.001 kg·m² about joint 7's axis (the Panda's: about 0.005) and
// no rotor inertia on the link side, so the scenarios hold the wrist with
// stiffer gains (docs/spatial.md §9).
TEST(SpatialSimulation, TheIiwaFaultRunStaysWithinKukasRangesAndSpeeds) {
  const hosmo::Scenario sc = hosmo::load_scenario(config("configs/scenarios/iiwa_faults.yaml"));
  ASSERT_EQ(sc.faults.size(), 3u);
  const hosmo::SimulationResult r = hosmo::simulate(sc);
  const hosmo::SpatialDescription& d = *sc.robot.spatial;
  ASSERT_EQ(r.q_true.rows(), 7);
  for (long i = 0; i < 7; ++i) {
    EXPECT_LT(r.dq.row(i).cwiseAbs().maxCoeff(), d.velocity_limits(i)) << "joint " << i + 1;
    EXPECT_GT(r.q_true.row(i).minCoeff(), d.position_min(i)) << "joint " << i + 1;
    EXPECT_LT(r.q_true.row(i).maxCoeff(), d.position_max(i)) << "joint " << i + 1;
  }
  // Each fault is injected on its joint, at the size the file gives.
  for (const auto& f : sc.faults) {
    const long k = std::lround((f.start + 0.5) / sc.robot.sample_time);
    EXPECT_NEAR(r.fault(f.joint, k), f.magnitude, 1e-12) << "joint " << f.joint + 1;
  }
  // simulate's limit report agrees: nothing to say here, and with the
  // excitation's softer wrist gains the wrist's speed and its worst instant.
  EXPECT_TRUE(hosmo::limit_excursions(sc, r).empty());
  hosmo::Scenario soft = sc;
  soft.controller.kp.tail(3).setConstant(400);
  soft.controller.kd.tail(3).setConstant(40);
  const hosmo::SimulationResult rs = hosmo::simulate(soft);
  long k6 = 0;
  const double v6 = rs.dq.row(5).cwiseAbs().maxCoeff(&k6);
  ASSERT_GT(v6, d.velocity_limits(5));
  std::string report;  // the lines as simulate prints them, one per joint
  for (const std::string& line : hosmo::limit_excursions(soft, rs)) report += line + "\n";
  EXPECT_EQ(report.rfind("joint 6: speed " + hosmo::format_significant(v6, 4) +
                             " rad/s at t = " + hosmo::format_significant(rs.t(k6), 6) +
                             " s, above its limit 2.356 rad/s",
                         0),
            0u)
      << report;
  for (long i = 0; i < 7; ++i)  // one line per joint over a limit, and only those
    EXPECT_EQ(report.find("joint " + std::to_string(i + 1) + ":") != std::string::npos,
              rs.dq.row(i).cwiseAbs().maxCoeff() > d.velocity_limits(i) ||
                  rs.q_true.row(i).minCoeff() < d.position_min(i) ||
                  rs.q_true.row(i).maxCoeff() > d.position_max(i))
        << "joint " << i + 1 << ": " << report;
  // tune's runs carry the same lines (its warning and --json list them):
  // the soft run over a limit, the bundled one within them.
  std::vector<hosmo::TuningRun> runs(2);
  runs[0].name = "soft";
  runs[0].scenario = soft;
  runs[1].name = "bundled";
  runs[1].scenario = sc;
  hosmo::ThreadPool pool(2);
  hosmo::simulate_runs(runs, pool);
  EXPECT_EQ(runs[0].limit_excursions, hosmo::limit_excursions(soft, rs));
  EXPECT_TRUE(runs[1].limit_excursions.empty());
  ASSERT_FALSE(hosmo::limit_excursion_lines(runs).empty());
  EXPECT_EQ(hosmo::limit_excursion_lines(runs).front(), "soft: " + runs[0].limit_excursions[0]);
}

// excite on a 7-joint arm: the defaults come from the robot's joint limits,
// the design stays inside them (checked on a finer grid than the
// optimiser's), starts at rest, and beats the bundled excitation's cond.
TEST(SpatialExcitation, APandaDesignWithinItsJointLimitsBeatsTheBundledOne) {
  const RobotDescription robot = hosmo::load_robot(config("configs/robots/franka_panda.yaml"));
  hosmo::ExcitationOptions o;
  o.max_evaluations = 1500;
  const hosmo::ExcitationResult r = hosmo::design_excitation(robot, o);
  EXPECT_LT(r.max_violation, 1e-3);
  const hosmo::Scenario bundled =
      hosmo::load_scenario(config("configs/scenarios/panda_excitation.yaml"));
  const auto b = hosmo::evaluate_excitation(robot, bundled.trajectory, o);
  EXPECT_LT(r.condition_number, b.condition_number);
  const auto& s = *robot.spatial;
  Eigen::VectorXd q, dq, ddq;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k / (2000.0 * r.trajectory.base_frequency);
    hosmo::evaluate_reference(r.trajectory, 7, t, q, dq, ddq);
    for (int i = 0; i < 7; ++i) {
      ASSERT_GE(q(i), s.position_min(i)) << "joint " << i + 1 << " at t = " << t;
      ASSERT_LE(q(i), s.position_max(i)) << "joint " << i + 1 << " at t = " << t;
      ASSERT_LE(std::abs(dq(i)), s.velocity_limits(i)) << "joint " << i + 1;
    }
    if (k == 0) {
      EXPECT_LT(dq.cwiseAbs().maxCoeff(), 1e-12);
    }
  }
  // A motion asked for beyond a joint's limits is refused, naming the joint.
  o.q0 = Eigen::VectorXd::Zero(7);
  try {
    (void)hosmo::design_excitation(robot, o);
    ADD_FAILURE() << "q0 = 0 puts joint 4 outside [-3.07, -0.07]";
  } catch (const hosmo::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 4"), std::string::npos) << e.what();
  }
}

}  // namespace

// --- physically consistent identification (identify --physical) ---

namespace {

/// A rigid body as a cloud of point masses: its ten standard parameters
/// and its pseudo-inertia Σ_k m_k [r_k; 1][r_k; 1]ᵀ, each by its definition.
struct PointCloud {
  Eigen::Matrix<double, 10, 1> pi;
  Eigen::Matrix4d J;
};

PointCloud point_cloud(std::mt19937& gen, int points) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PointCloud c;
  c.pi.setZero();
  c.J.setZero();
  for (int k = 0; k < points; ++k) {
    const double m = 0.2 + (u(gen) + 1.0);
    const Eigen::Vector3d r(0.3 * u(gen) + 0.1, 0.2 * u(gen), 0.4 * u(gen) - 0.1);
    const Eigen::Matrix3d I =
        m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    c.pi.head<6>() +=
        Eigen::Matrix<double, 6, 1>(I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
    c.pi.segment<3>(6) += m * r;
    c.pi(9) += m;
    Eigen::Vector4d h;
    h << r, 1.0;
    c.J += m * h * h.transpose();
  }
  return c;
}

}  // namespace

TEST(PhysicalConsistency, LogCholeskyRoundTripsEveryRigidBody) {
  std::mt19937 gen(11);
  for (int trial = 0; trial < 200; ++trial) {
    const PointCloud c = point_cloud(gen, 4 + trial % 5);
    const Eigen::Matrix4d J = hosmo::pseudo_inertia(c.pi.data());
    EXPECT_LT((J - c.J).norm(), 1e-12 * c.J.norm()) << "pseudo-inertia of a point cloud";
    double x[10], back[10];
    ASSERT_TRUE(hosmo::log_cholesky_from_standard(c.pi.data(), x));
    hosmo::standard_from_log_cholesky(x, back);
    for (int j = 0; j < 10; ++j) EXPECT_NEAR(back[j], c.pi(j), 1e-12 * c.pi.norm()) << j;
  }
}

TEST(PhysicalConsistency, EveryLogCholeskyValueIsARigidBody) {
  // Any ten numbers give positive mass, and an inertia about the centre of
  // mass that is positive definite and meets the triangle inequalities.
  std::mt19937 gen(12);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 500; ++trial) {
    double x[10], pi[10];
    for (double& v : x) v = u(gen);
    hosmo::standard_from_log_cholesky(x, pi);
    const double m = pi[9];
    ASSERT_GT(m, 0);
    const Eigen::Vector3d c = Eigen::Vector3d(pi[6], pi[7], pi[8]) / m;
    Eigen::Matrix3d I;
    I << pi[0], pi[1], pi[2], pi[1], pi[3], pi[4], pi[2], pi[4], pi[5];
    const Eigen::Matrix3d Ic =
        I - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Ic).eigenvalues();
    EXPECT_GT(e(0), 0);
    EXPECT_GE(e(0) + e(1), e(2) * (1 - 1e-12));
    EXPECT_GT(hosmo::link_feasibility(Eigen::Map<const Eigen::VectorXd>(pi, 10), 1)(0), 0);
  }
}

TEST(PhysicalConsistency, AThinRodAboutItsAxisIsNotARigidBody) {
  // Ixx > Iyy + Izz (a triangle inequality broken): no mass distribution has it.
  const double pi[10] = {3.0, 0, 0, 1.0, 0, 1.0, 0, 0, 0, 1.0};
  double x[10];
  EXPECT_FALSE(hosmo::log_cholesky_from_standard(pi, x));
  EXPECT_LT(hosmo::link_feasibility(Eigen::Map<const Eigen::VectorXd>(pi, 10), 1)(0), 0);
  const double negative_mass[10] = {1, 0, 0, 1, 0, 1, 0, 0, 0, -1.0};
  EXPECT_FALSE(hosmo::log_cholesky_from_standard(negative_mass, x));
}

// A Panda whose links are the nominal ones 0.8 to 1.2 times as dense (rigid
// bodies, within the robot file's ±32 % prior but not at its mean), logged
// with noise: the physically
// consistent fit makes every link a rigid body and B(q) positive definite,
// fits the data no better than the unconstrained ML (it is a constrained
// minimum of the same cost), and its base parameters stay within 3σ of the
// truth.
TEST(PhysicalConsistency, APandaFitIsARigidBodyPerLinkAndRecoversTheTruth) {
  const RobotDescription nominal = hosmo::load_robot(config("configs/robots/franka_panda.yaml"));
  constexpr int N = 7;
  Eigen::VectorXd pi = hosmo::select_standard(N, nominal.spatial->standard, nominal.extras);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> scale(0.8, 1.2);
  ASSERT_TRUE((hosmo::link_feasibility(pi, N).array() > 0).all()) << "the nominal Panda";
  for (int l = 0; l < N; ++l) pi.segment<10>(10 * l) *= scale(gen);  // each link denser or lighter
  ASSERT_TRUE((hosmo::link_feasibility(pi, N).array() > 0).all());
  RobotDescription plant = nominal;
  plant.parameters = nominal.base->combination * pi;
  const hosmo::Scenario sc = panda_excitation(plant, 43, gen);
  const hosmo::SimulationResult r = hosmo::simulate(sc);
  hosmo::JointLog log;
  log.source = "panda.csv";
  log.t = r.t, log.q = r.q, log.tau = r.tau;
  hosmo::IdentifyOptions o;
  o.extras = nominal.extras;
  o.physical = true;
  const hosmo::IdentifySummary s = hosmo::identify(nominal, {{log, "panda.csv", "x"}}, {}, o);
  ASSERT_TRUE(s.physical.has_value());
  const hosmo::PhysicalFit& f = *s.physical;
  const hosmo::ModelFile& m = s.model;
  EXPECT_EQ(m.method, "ml+physical");
  EXPECT_TRUE((f.link_min_eigenvalue.array() > 0).all()) << f.link_min_eigenvalue.transpose();
  EXPECT_GT(m.min_inertia_eigenvalue, 0);
  EXPECT_LT((nominal.base->combination * f.standard - m.values).norm(), 1e-12 * m.values.norm());
  EXPECT_GE(f.data_cost, f.unconstrained_data_cost * (1 - 1e-9));
  const Eigen::VectorXd truth = sc.robot.parameters;
  const long p = truth.size();
  int within = 0, within_unconstrained = 0;
  for (long i = 0; i < p; ++i) {
    const double sd = std::sqrt(m.covariance(i, i));
    within += std::abs(m.values(i) - truth(i)) <= 3 * sd;
    within_unconstrained += std::abs(s.unconstrained_theta(i) - truth(i)) <= 3 * sd;
  }
  EXPECT_GE(within, static_cast<int>(0.9 * static_cast<double>(p)))
      << "of " << p << " within 3σ (unconstrained: " << within_unconstrained << "); " << f.report;
  EXPECT_LT(m.fit[0].relative_error_total, 0.05);
}
