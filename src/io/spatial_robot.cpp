/// @file
/// The spatial kinematics section of `hosmo-robot/1` (docs/formats.md):
/// a modified or classic DH table with nominal links, a URDF file read with
/// urdfdom, or the general frame list hosmo writes into model and observer
/// files (self-contained: no URDF needed to deploy).
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string_view>

#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/spatial_model.hpp"
#include "hosmo/io/output.hpp"
#include "spatial_robot.hpp"

namespace hosmo::detail {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A rigid transform (rotation, translation).
struct Pose {
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.p + p}; }
};

Pose rot_x(double a) {
  return {Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(), Vector3d::Zero()};
}
Pose rot_z(double a) {
  return {Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(), Vector3d::Zero()};
}
Pose trans(double x, double y, double z) { return {Matrix3d::Identity(), Vector3d(x, y, z)}; }
Pose from_rpy(const Vector3d& xyz, const Vector3d& rpy) {
  // URDF: fixed-axis roll about x, then pitch about y, then yaw about z.
  const Matrix3d R = (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
                      Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
                         .toRotationMatrix();
  return {R, xyz};
}

/// Inertial parameters of one body about a frame's origin, in that frame.
struct Body {
  double m = 0;
  Vector3d h = Vector3d::Zero();  ///< m c
  Matrix3d I = Matrix3d::Zero();  ///< about the origin
  /// Adds a body of mass m, centre of mass c and inertia Ic about it (in this frame).
  void add(double mass, const Vector3d& c, const Matrix3d& Ic) {
    m += mass;
    h += mass * c;
    I += Ic + mass * (c.squaredNorm() * Matrix3d::Identity() - c * c.transpose());
  }
};

Vector3d vec3(YamlMap& m, const std::string& key, const Vector3d& fallback) {
  if (!m.has(key)) return fallback;
  const Eigen::VectorXd v = sized(m, key, 3);
  return Vector3d(v(0), v(1), v(2));
}

/// A body's inertia about its centre of mass: finite, positive
/// semi-definite, and the triangle inequality of its principal moments.
bool physical_inertia(const Matrix3d& I) {
  if (!I.allFinite()) return false;
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(I, Eigen::EigenvaluesOnly);
  const Vector3d e = es.eigenvalues();
  return !(e(0) < 0 || e(0) + e(1) < e(2) * (1 - 1e-9));
}

Matrix3d inertia6(YamlMap& m, const std::string& key) {
  const Eigen::VectorXd v = sized(m, key, 6);
  Matrix3d I;
  I << v(0), v(1), v(2), v(1), v(3), v(4), v(2), v(4), v(5);
  if (!physical_inertia(I))
    throw m.error(key,
                  "[ixx, ixy, ixz, iyy, iyz, izz] about the centre of mass must be positive "
                  "semi-definite and satisfy the triangle inequality");
  return I;
}

/// Nominal standard parameters of the links (10 per link), in chain frames.
void put_body(Eigen::VectorXd& standard, int i, const Body& b) {
  standard.segment<10>(10 * i) << b.I(0, 0), b.I(0, 1), b.I(0, 2), b.I(1, 1), b.I(1, 2), b.I(2, 2),
      b.h(0), b.h(1), b.h(2), b.m;
}

/// Links in their own frames (DH form): mass, com, inertia about the com.
std::vector<Body> read_links(YamlMap& top, int n, const std::vector<Pose>& link_in_chain) {
  auto links = top.maps("links");
  if (static_cast<long>(links.size()) != n)
    throw top.error("links", "expected one entry per joint (" + std::to_string(n) + ")");
  std::vector<Body> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    auto& l = links[static_cast<std::size_t>(i)];
    const double m = l.number("mass");
    if (!(m >= 0)) throw l.error("mass", "must be non-negative");
    const Vector3d c = vec3(l, "com", Vector3d::Zero());
    const Matrix3d Ic = l.has("inertia") ? inertia6(l, "inertia") : Matrix3d::Zero();
    l.finish();
    const Pose& X = link_in_chain[static_cast<std::size_t>(i)];
    out[static_cast<std::size_t>(i)].add(m, X.R * c + X.p, X.R * Ic * X.R.transpose());
  }
  return out;
}

JointType joint_type(YamlMap& m, const std::string& key) {
  const std::string t = m.string(key, "revolute");
  if (t == "revolute") return JointType::revolute;
  if (t == "prismatic") return JointType::prismatic;
  throw m.error(key, "must be 'revolute' or 'prismatic', got '" + t + "'");
}

ChainJoint chain_joint(const Pose& F, JointType type) {
  ChainJoint j;
  j.R = F.R;
  j.p = F.p;
  j.type = type;
  return j;
}

/// The joints and the links' frames of a DH table.
void read_dh(YamlMap& k, const std::string& convention, int n, SpatialDescription& s,
             std::vector<Pose>& link_in_chain, Pose& last) {
  auto rows = k.maps("table");
  if (static_cast<long>(rows.size()) != n)
    throw k.error("table", "expected one row per joint (" + std::to_string(n) + ")");
  Pose post_prev;  // classic: the part of row i−1 after its motion
  for (int i = 0; i < n; ++i) {
    auto& r = rows[static_cast<std::size_t>(i)];
    const double a = r.number("a", 0.0), d = r.number("d", 0.0), alpha = r.number("alpha", 0.0),
                 theta = r.number("theta", 0.0);
    const JointType type = joint_type(r, "type");
    r.finish();
    if (convention == "modified") {
      DhJoint dh{a, alpha, d, theta, type};
      s.joints.push_back(ChainJoint::modified_dh(dh));
      link_in_chain.push_back(Pose{});
    } else {
      // Classic: T_i = Rz(θ) Tz(d) Tx(a) Rx(α) with the motion in θ or d.
      const bool rev = type == JointType::revolute;
      const Pose pre = rev ? Pose{} : rot_z(theta);
      const Pose post = rev ? rot_z(theta) * trans(0, 0, d) * trans(a, 0, 0) * rot_x(alpha)
                            : trans(0, 0, d) * trans(a, 0, 0) * rot_x(alpha);
      s.joints.push_back(chain_joint(post_prev * pre, type));
      link_in_chain.push_back(post);
      post_prev = post;
    }
  }
  last = convention == "modified" ? Pose{} : post_prev;
}

/// Collects urdfdom's messages so that a parse failure can say why.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      messages += (messages.empty() ? "" : "; ") + text;
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) ++errors;
  }
  std::string messages;
  int errors = 0;  ///< urdfdom may log an error and go on (a bad <mass> becomes 0)
};

bool finite_pose(const urdf::Pose& u) {
  double x, y, z, w;
  u.rotation.getQuaternion(x, y, z, w);
  const double q2 = x * x + y * y + z * z + w * w;
  return std::isfinite(u.position.x) && std::isfinite(u.position.y) &&
         std::isfinite(u.position.z) && std::isfinite(q2) && q2 > 0;
}

Pose pose_of(const urdf::Pose& u) {
  double x, y, z, w;
  u.rotation.getQuaternion(x, y, z, w);
  return {Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix(),
          Vector3d(u.position.x, u.position.y, u.position.z)};
}

/// Why `text` is not well-formed UTF-8 (RFC 3629: no overlong forms, no
/// surrogates, nothing above U+10FFFF) or holds a NUL byte, with the
/// offending byte's offset in `at`; "" if it is well formed.  tinyxml 2.6,
/// which urdfdom parses with, steps over a character by its lead byte
/// alone: a lead byte among the last bytes of the text sends it past the
/// end of the buffer (fuzz_urdf found a heap overflow so).  In well-formed
/// UTF-8 every lead byte is followed by all of its character.
std::string utf8_fault(std::string_view text, std::size_t& at) {
  const auto* u = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  const auto byte = [&](std::size_t i) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", u[i]);
    return std::string(hex);
  };
  const auto stray = [&](std::size_t i) {
    at = i;
    return "the byte at offset " + std::to_string(i) + " (" + byte(i) +
           ") is not part of a UTF-8 character";
  };
  for (std::size_t i = 0; i < n;) {
    const unsigned c = u[i];
    if (c == 0) {
      at = i;
      return "the byte at offset " + std::to_string(i) + " is NUL";
    }
    if (c < 0x80) {
      ++i;
      continue;
    }
    int more = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the range of the second byte
    if (c >= 0xC2 && c <= 0xDF)
      more = 1;
    else if (c >= 0xE0 && c <= 0xEF)
      more = 2, lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
    else if (c >= 0xF0 && c <= 0xF4)
      more = 3, lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
    else
      return stray(i);
    for (int k = 1; k <= more; ++k) {
      if (i + k >= n) {
        at = i;
        return "the file ends inside a UTF-8 character (its first byte, " + byte(i) +
               ", at offset " + std::to_string(i) + ")";
      }
      const unsigned b = u[i + k];
      if (b < (k == 1 ? lo : 0x80u) || b > (k == 1 ? hi : 0xBFu)) return stray(i);
    }
    i += more + 1;
  }
  return "";
}

/// The chain from base_link to tip_link of a URDF: fixed joints are folded
/// into the transforms, and the inertia of links behind a fixed joint into
/// the moving body they ride on.
void read_urdf(YamlMap& k, const std::string& robot_file, SpatialDescription& s,
               std::vector<Body>& bodies, RobotDescription& r, bool has_torque_limits) {
  const std::string rel = k.string("urdf");
  const std::string file = resolve_relative(robot_file, rel);
  s.urdf = rel;
  try {
    check_input_file(file, /*allow_stdin=*/false);
  } catch (const InputError& e) {
    throw k.error("urdf", std::string(e.what()));
  }
  std::string text = read_input_file(file);
  std::size_t at = 0;
  if (const std::string why = utf8_fault(text, at); !why.empty())
    throw InputError::at(
        file, 1 + static_cast<long>(std::count(text.begin(), text.begin() + at, '\n')), "",
        "not a valid URDF: " + why +
            "; hosmo reads URDF files as UTF-8 text: save the file as UTF-8");
  // Belt and braces: tinyxml reads up to the first NUL, and a step of up
  // to 4 bytes past it stays inside these NULs.
  text.append(8, '\0');
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  console_bridge::restorePreviousOutputHandler();
  // A link holds its children by shared_ptr: parent links that loop (a
  // joint whose parent is its own descendant, which urdfdom accepts) would
  // keep each other alive.  The links' child lists are cleared on the way
  // out, also when an error is thrown.
  struct BreakCycles {
    urdf::ModelInterfaceSharedPtr m;
    ~BreakCycles() {
      if (m)
        for (auto& entry : m->links_)
          if (entry.second) entry.second->child_links.clear(), entry.second->child_joints.clear();
    }
  } break_cycles{model};
  // urdfdom logs some errors and returns a model anyway: an <inertial>
  // whose mass or inertia is not a number is left at zero, in silence.
  if (!model || handler.errors > 0)
    throw InputError::at(
        file, 0, "",
        "not a valid URDF (urdfdom: " +
            (handler.messages.empty() ? std::string("no reason given") : handler.messages) + ")");
  const std::string base = k.string("base_link", model->getRoot() ? model->getRoot()->name : "");
  const std::string tip = k.string("tip_link");
  if (!model->getLink(base)) throw k.error("base_link", "no link '" + base + "' in " + rel);
  urdf::LinkConstSharedPtr link = model->getLink(tip);
  if (!link) throw k.error("tip_link", "no link '" + tip + "' in " + rel);
  std::vector<urdf::LinkConstSharedPtr> path;  // tip … first link after base
  while (link && link->name != base) {
    // urdfdom accepts a joint whose parent is its own descendant: the
    // parents then loop, and this walk would not end (fuzz_urdf found it).
    if (path.size() >= model->links_.size())
      throw k.error("tip_link", "the parent links above '" + tip + "' form a loop in " + rel +
                                    " (a joint's parent is one of its own descendants)");
    path.push_back(link);
    link = link->getParent();
  }
  if (!link)
    throw k.error("tip_link", "'" + tip + "' is not below base_link '" + base + "' in " + rel);
  std::reverse(path.begin(), path.end());

  Pose link_in_chain;  // the current link's frame in the last moving joint's frame (or the base)
  int moving = -1;
  std::vector<double> lo, hi, vel, eff;
  for (const auto& child : path) {
    const urdf::JointSharedPtr& j = child->parent_joint;
    const std::string where = rel + ": joint '" + j->name + "'";
    // urdfdom reads "nan" and "inf" as numbers: every value used is checked.
    if (!finite_pose(j->parent_to_joint_origin_transform))
      throw k.error("urdf", where + ": its <origin> xyz and rpy must be finite numbers");
    const Pose origin = pose_of(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      link_in_chain = link_in_chain * origin;
    } else if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS ||
               j->type == urdf::Joint::PRISMATIC) {
      if (j->mimic) throw k.error("urdf", where + " mimics another joint: not fully actuated");
      Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
      if (!axis.allFinite()) throw k.error("urdf", where + ": its <axis> must be finite numbers");
      if (!(axis.norm() > 0)) throw k.error("urdf", where + " has a zero axis");
      axis.normalize();
      const Matrix3d Ra =
          Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
      const Pose F = link_in_chain * origin * Pose{Ra, Vector3d::Zero()};
      s.joints.push_back(chain_joint(
          F, j->type == urdf::Joint::PRISMATIC ? JointType::prismatic : JointType::revolute));
      bodies.emplace_back();
      link_in_chain = Pose{Ra.transpose(), Vector3d::Zero()};
      ++moving;
      const bool limited = j->type != urdf::Joint::CONTINUOUS && j->limits;
      if (limited && !(std::isfinite(j->limits->lower) && std::isfinite(j->limits->upper) &&
                       j->limits->lower <= j->limits->upper))
        throw k.error("urdf", where +
                                  ": its <limit> lower and upper must be finite, lower <= "
                                  "upper (a joint without position limits is 'continuous')");
      if (j->limits && !(std::isfinite(j->limits->velocity) && j->limits->velocity >= 0 &&
                         std::isfinite(j->limits->effort) && j->limits->effort >= 0))
        throw k.error("urdf", where +
                                  ": its <limit> velocity and effort must be finite and "
                                  "non-negative (0: not given)");
      lo.push_back(limited ? j->limits->lower : -kInf);
      hi.push_back(limited ? j->limits->upper : kInf);
      vel.push_back(j->limits && j->limits->velocity > 0 ? j->limits->velocity : kInf);
      eff.push_back(j->limits && j->limits->effort > 0 ? j->limits->effort : kInf);
    } else {
      throw k.error("urdf", where +
                                " is floating or planar: only revolute, continuous, "
                                "prismatic and fixed joints make a serial arm");
    }
    if (moving >= 0 && child->inertial) {
      const urdf::Inertial& in = *child->inertial;
      const std::string link = rel + ": link '" + child->name + "'";
      if (!(std::isfinite(in.mass) && in.mass >= 0))
        throw k.error("urdf", link + ": its <mass> must be a finite, non-negative number");
      if (!finite_pose(in.origin))
        throw k.error("urdf", link + ": its <inertial> <origin> must be finite numbers");
      Matrix3d Ic;
      Ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      if (!physical_inertia(Ic))
        throw k.error("urdf", link +
                                  ": its <inertia> about the centre of mass must be finite, "
                                  "positive semi-definite and satisfy the triangle inequality");
      const Pose X = link_in_chain * pose_of(in.origin);
      bodies.back().add(in.mass, X.p, X.R * Ic * X.R.transpose());
    }
  }
  const int n = static_cast<int>(s.joints.size());
  if (n != r.joints)
    throw k.error("urdf", rel + " has " + std::to_string(n) + " moving joints from '" + base +
                              "' to '" + tip +
                              "', the robot file says joints: " + std::to_string(r.joints));
  s.tip_R = link_in_chain.R;
  s.tip_p = link_in_chain.p;
  s.position_min = Eigen::Map<Eigen::VectorXd>(lo.data(), n);
  s.position_max = Eigen::Map<Eigen::VectorXd>(hi.data(), n);
  s.velocity_limits = Eigen::Map<Eigen::VectorXd>(vel.data(), n);
  if (!has_torque_limits) r.torque_limits = Eigen::Map<Eigen::VectorXd>(eff.data(), n);
}

Eigen::VectorXd row_major(const Matrix3d& R) {
  Eigen::VectorXd v(9);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v(3 * r + c) = R(r, c);
  return v;
}

Matrix3d rotation9(YamlMap& m, const std::string& key) {
  const Eigen::VectorXd v = sized(m, key, 9);
  Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = v(3 * r + c);
  if (!((R * R.transpose() - Matrix3d::Identity()).norm() < 1e-9) || !(R.determinant() > 0))
    throw m.error(key, "must be a rotation matrix (9 numbers, row by row, orthonormal, det +1)");
  return R;
}

}  // namespace

void parse_spatial(YamlMap& top, RobotDescription& r, bool has_torque_limits) {
  const int n = r.joints;
  auto s = std::make_shared<SpatialDescription>();
  auto k = top.map("kinematics");
  s->gravity = vec3(k, "gravity", Vector3d(0, 0, -9.81));
  if (!s->gravity.allFinite()) throw k.error("gravity", "must be finite");
  const int forms = int(k.has("dh")) + int(k.has("urdf")) + int(k.has("frames"));
  if (forms != 1)
    throw k.error("dh",
                  "give exactly one of 'dh: modified|classic' with a 'table', "
                  "'urdf: FILE' with 'tip_link', or 'frames'");
  std::vector<Body> bodies;
  Pose last;
  if (k.has("urdf")) {
    s->kinematics = "urdf";
    read_urdf(k, top.file(), *s, bodies, r, has_torque_limits);
    if (top.has("links"))
      throw top.error("links",
                      "the URDF's <inertial> elements are the nominal links: remove 'links'");
  } else if (k.has("dh")) {
    const std::string conv = k.string("dh");
    if (conv != "modified" && conv != "classic")
      throw k.error("dh", "must be 'modified' (Craig) or 'classic', got '" + conv + "'");
    s->kinematics = conv + "_dh";
    std::vector<Pose> link_in_chain;
    read_dh(k, conv, n, *s, link_in_chain, last);
    bodies = read_links(top, n, link_in_chain);
  } else {
    s->kinematics = "frames";
    auto frames = k.maps("frames");
    if (static_cast<long>(frames.size()) != n)
      throw k.error("frames", "expected one frame per joint (" + std::to_string(n) + ")");
    for (auto& f : frames) {
      ChainJoint j;
      j.R = rotation9(f, "R");
      const Eigen::VectorXd p = sized(f, "p", 3);
      j.p = p;
      j.type = joint_type(f, "type");
      f.finish();
      s->joints.push_back(j);
    }
  }
  if (k.has("flange")) {
    auto f = k.map("flange");
    const Pose fl = from_rpy(vec3(f, "xyz", Vector3d::Zero()), vec3(f, "rpy", Vector3d::Zero()));
    f.finish();
    if (s->kinematics == "urdf")
      throw k.error("flange", "the URDF's tip_link is the flange: remove 'flange'");
    last = last * fl;
  }
  if (k.has("tip")) {
    auto t = k.map("tip");
    last.R = rotation9(t, "R");
    last.p = sized(t, "p", 3);
    t.finish();
  }
  if (s->kinematics != "urdf") {
    s->tip_R = last.R;
    s->tip_p = last.p;
  }
  k.finish();

  // Nominal standard parameters: 10 per link, then fv, fc, ia, off.
  s->standard = Eigen::VectorXd::Zero(14 * n);
  if (s->kinematics == "frames") {
    auto sp = top.map("standard_parameters");
    s->standard = sized(sp, "values", 14 * n);
    s->standard_variance = sized(sp, "variances", 14 * n, 0.0);
    if ((s->standard_variance.array() < 0).any())
      throw sp.error("variances", "must be non-negative");
    sp.finish();
  } else {
    for (int i = 0; i < n; ++i) put_body(s->standard, i, bodies[static_cast<std::size_t>(i)]);
  }
  const char* blocks[] = {"viscous", "coulomb", "armature", "offset"};
  RegressorExtras extras;
  for (int b = 0; b < 4; ++b) {
    if (!top.has(blocks[b])) continue;
    const Eigen::VectorXd v = sized(top, blocks[b], n);
    if (b < 3 && (v.array() < 0).any()) throw top.error(blocks[b], "must be non-negative");
    s->standard.segment(10 * n + b * n, n) = v;
    if (b == 1) extras.coulomb = true;
    if (b == 2) extras.armature = true;
    if (b == 3) extras.offset = true;
  }
  if (top.has("extras")) {
    extras = parse_extras(top.strings("extras"), top.file() + ": extras");
  }
  if (s->kinematics != "frames") {
    const double rel = top.number("nominal_relative_variance", 0.0);
    if (!(rel >= 0)) throw top.error("nominal_relative_variance", "must be non-negative");
    s->standard_variance = rel * s->standard.cwiseAbs2();
  }
  if (top.has("position_limits")) {
    auto pl = top.map("position_limits");
    s->position_min = sized(pl, "min", n);
    s->position_max = sized(pl, "max", n);
    pl.finish();
    if (!(s->position_min.array() < s->position_max.array()).all())
      throw top.error("position_limits", "every min must be below its max");
  }
  if (top.has("velocity_limits")) {
    s->velocity_limits = sized(top, "velocity_limits", n);
    if (!(s->velocity_limits.array() > 0).all())
      throw top.error("velocity_limits", "must be positive");
  }
  if (s->position_min.size() != n) {
    s->position_min = Eigen::VectorXd::Constant(n, -kInf);
    s->position_max = Eigen::VectorXd::Constant(n, kInf);
  }
  if (s->velocity_limits.size() != n) s->velocity_limits = Eigen::VectorXd::Constant(n, kInf);
  r.extras = extras;
  const bool frames = s->kinematics == "frames";
  r.spatial = std::move(s);
  set_nominal_base_parameters(r);
  // θ = β: the nominal base parameters, or in the self-contained form hosmo
  // writes (frames), the identified ones under `parameters`.
  if (top.has("parameters")) {
    if (!frames)
      throw top.error("parameters",
                      "a spatial arm given by a DH table or a URDF has no 'parameters': its θ is "
                      "the base set of its links' parameters");
    auto p = top.map("parameters");
    if (const auto names = p.strings("names"); names != r.parameter_names) {
      // Another build may pivot onto other columns where norms tie to
      // rounding; any base set of the same regressor is as good.
      try {
        r.base = spatial_base_named(*r.spatial, extras, r.coulomb_velocity, names);
        r.parameter_names = names;
      } catch (const InputError& why) {
        std::string expect;
        for (const auto& name : r.parameter_names) expect += (expect.empty() ? "" : ", ") + name;
        throw p.error("names", "must be a base set of these frames and extras (" +
                                   std::string(why.what()) + "), such as [" + expect + "]");
      }
    }
    const long np = static_cast<long>(r.parameter_names.size());
    r.parameters = sized(p, "values", np);
    r.variances = sized(p, "variances", np, 0.0);
    if ((r.variances.array() < 0).any()) throw p.error("variances", "must be non-negative");
    p.finish();
  }
}

void emit_spatial(YAML::Emitter& e, const RobotDescription& r) {
  const SpatialDescription& s = *r.spatial;
  e << YAML::Key << "kinematics" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const ChainJoint& j : s.joints) {
    e << YAML::BeginMap;
    e << YAML::Key << "type" << YAML::Value
      << (j.type == JointType::revolute ? "revolute" : "prismatic");
    e << YAML::Key << "R" << YAML::Value, emit_numbers(e, row_major(j.R));
    e << YAML::Key << "p" << YAML::Value, emit_numbers(e, Eigen::VectorXd(j.p));
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "tip" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "R" << YAML::Value, emit_numbers(e, row_major(s.tip_R));
  e << YAML::Key << "p" << YAML::Value, emit_numbers(e, Eigen::VectorXd(s.tip_p));
  e << YAML::EndMap;
  e << YAML::Key << "gravity" << YAML::Value, emit_numbers(e, Eigen::VectorXd(s.gravity));
  e << YAML::EndMap;
  e << YAML::Key << "standard_parameters" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "values" << YAML::Value, emit_numbers(e, s.standard);
  e << YAML::Key << "variances" << YAML::Value, emit_numbers(e, s.standard_variance);
  e << YAML::EndMap;
  e << YAML::Key << "extras" << YAML::Value, emit_names(e, extras_names(r.extras));
  if (s.position_min.allFinite() && s.position_max.allFinite()) {
    e << YAML::Key << "position_limits" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "min" << YAML::Value, emit_numbers(e, s.position_min);
    e << YAML::Key << "max" << YAML::Value, emit_numbers(e, s.position_max);
    e << YAML::EndMap;
  }
  if (s.velocity_limits.allFinite())
    e << YAML::Key << "velocity_limits" << YAML::Value, emit_numbers(e, s.velocity_limits);
  // θ (the base set β for the extras), which may be identified rather than
  // the nominal standard parameters' P π: a reader restores it as it is.
  e << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "names" << YAML::Value, emit_names(e, r.parameter_names);
  e << YAML::Key << "values" << YAML::Value, emit_numbers(e, r.parameters);
  e << YAML::Key << "variances" << YAML::Value, emit_numbers(e, r.variances);
  e << YAML::EndMap;
}

}  // namespace hosmo::detail
