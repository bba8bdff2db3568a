/// @file
/// Spatial serial chain of revolute and prismatic joints (modified DH,
/// Craig's convention), a second model family of the model interface
/// (hosmo/core/model_interface.hpp):
/// - inverse dynamics by the recursive Newton–Euler algorithm;
/// - B(q) by the composite rigid body algorithm;
/// - n(q, q̇) = C(q, q̇) q̇ + g(q) + friction by Newton–Euler with q̈ = 0;
/// - forward dynamics by an LDLᵀ of B;
/// - the regressor Φ(q, q̇, q̈) of the standard parameters, from the same
///   recursion written linear in them.
///
/// Frames (Craig): frame i is attached to link i, its z axis is joint i's
/// axis, and T_{i−1,i} = Rx(α_i) Tx(a_i) Rz(θ_i) Tz(d_i) with θ_i = q_i + θ0_i
/// (revolute) or d_i = q_i + d0_i (prismatic).  Gravity is a vector in the
/// base frame (for an upright base (0, 0, −9.81) m/s²).
///
/// Standard parameters of link i, in its own frame, in Khalil's order:
///   XX_i XY_i XZ_i YY_i YZ_i ZZ_i  (inertia about the frame's origin, kg·m²)
///   MX_i MY_i MZ_i                 (first moment m_i c_i, kg·m)
///   M_i                            (mass, kg)
/// then per joint: viscous friction fv_i, and the extras in the planar
/// arm's order: Coulomb fc_i (smooth sign tanh(q̇/v_c)), armature ia_i
/// (rotor inertia × gear ratio², added to B_ii), offset off_i.
///
/// Templated on the scalar (ceres::Jet passes); every member function is
/// allocation-free for fixed N and noexcept.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "hosmo/core/dual.hpp"
#include "hosmo/core/planar_arm.hpp"  // RegressorExtras

// The recursions' hot functions inline every call in them.  GCC 12 left
// Eigen's fixed-size 3-vector sums and 3 × 3 products in them as
// out-of-line calls (a third of the 7-joint momentum step); inlined, the
// arithmetic and its order are the same, so are the results, to the bit
// (the verb digests, the Panda's identify, observe and tune outputs were
// compared), and the step is up to a third faster (docs/benchmarks.md).
#if defined(__GNUC__)
#define HOSMO_FLATTEN [[gnu::flatten]]
#else
#define HOSMO_FLATTEN
#endif

namespace hosmo {

enum class JointType { revolute, prismatic };

/// One joint of a modified DH table (Craig).
struct DhJoint {
  double a = 0.0;      ///< m, along x_{i−1}
  double alpha = 0.0;  ///< rad, about x_{i−1}
  double d = 0.0;      ///< m, along z_i (the offset d0 for a prismatic joint)
  double theta = 0.0;  ///< rad, about z_i (the offset θ0 for a revolute joint)
  JointType type = JointType::revolute;
};

/// One joint in the general form every description reduces to: frame i is
/// frame i−1 moved by the fixed transform (R, p), then rotated about (or
/// translated along) its own z axis by q_i.  A modified DH row is
/// R = Rx(α) Rz(θ0), p = (a, −sin α · d, cos α · d); a URDF joint is its
/// origin followed by the rotation that takes z onto its axis.
struct ChainJoint {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  JointType type = JointType::revolute;

  /// The fixed part of a modified DH row: T = Rx(α) Tx(a) Rz(θ0) Tz(d0) · motion(q).
  static ChainJoint modified_dh(const DhJoint& j) {
    ChainJoint c;
    c.R = (Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(j.theta, Eigen::Vector3d::UnitZ()))
              .toRotationMatrix();
    c.p = Eigen::Vector3d(j.a, -std::sin(j.alpha) * j.d, std::cos(j.alpha) * j.d);
    c.type = j.type;
    return c;
  }
};

/// Kinematics of a spatial chain.
template <int N>
struct ChainGeometry {
  std::array<ChainJoint, N> joints{};
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< in the base frame (m/s²)
  double coulomb_velocity = 0.01;  ///< v_c of the smooth sign tanh(q̇/v_c) (rad/s or m/s)
  Eigen::Matrix3d tip_R = Eigen::Matrix3d::Identity();  ///< flange in frame N
  Eigen::Vector3d tip_p = Eigen::Vector3d::Zero();

  /// From a modified DH table (Craig).
  static ChainGeometry modified_dh(const std::array<DhJoint, N>& table) {
    ChainGeometry g;
    for (std::size_t i = 0; i < table.size(); ++i) g.joints[i] = ChainJoint::modified_dh(table[i]);
    return g;
  }
};

/// Inertial parameters of one link about its frame's origin, in its frame.
template <typename Scalar>
struct LinkParameters {
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
  Scalar mass = Scalar(0);
  Vec3 first_moment = Vec3::Zero();  ///< m c (kg·m)
  Mat3 inertia = Mat3::Zero();       ///< about the frame's origin (kg·m²)

  /// From the mass, the centre of mass c and the inertia about the centre
  /// of mass (all in the link frame): I_o = I_c − m S(c) S(c) (Steiner).
  static LinkParameters from_com(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
    LinkParameters p;
    Eigen::Matrix3d S;
    S << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
    p.mass = Scalar(m);
    p.first_moment = (m * c).template cast<Scalar>();
    p.inertia = (Ic - m * S * S).template cast<Scalar>();
    return p;
  }
};

/// Names of a spatial chain's standard parameters, in θ's order.
inline std::vector<std::string> spatial_parameter_names(int n, const RegressorExtras& extras) {
  static const char* const link[] = {"XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M"};
  std::vector<std::string> names;
  for (int i = 1; i <= n; ++i)
    for (const char* p : link) names.push_back(p + std::to_string(i));
  append_joint_names(names, "fv", 1, n);
  append_extra_names(names, extras, 1, n);
  return names;
}

/// Number of standard parameters: 10 per link, viscous friction per joint, extras.
constexpr int spatial_parameter_count(int n, const RegressorExtras& extras) noexcept {
  return 11 * n + n * extras.blocks();
}

/// Every parameter of a spatial chain.
template <typename Scalar, int N>
struct ChainParameters {
  using Vec = Eigen::Matrix<Scalar, N, 1>;
  std::array<LinkParameters<Scalar>, N> links{};
  Vec viscous = Vec::Zero();
  Vec coulomb = Vec::Zero();
  Vec armature = Vec::Zero();
  Vec offset = Vec::Zero();

  /// θ in the order of spatial_parameter_names (disabled extras omitted).
  [[nodiscard]] Eigen::Matrix<Scalar, Eigen::Dynamic, 1> to_theta(
      const RegressorExtras& extras) const {
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> t(spatial_parameter_count(N, extras));
    for (int i = 0; i < N; ++i) {
      const auto& l = links[static_cast<std::size_t>(i)];
      t.template segment<10>(10 * i) << l.inertia(0, 0), l.inertia(0, 1), l.inertia(0, 2),
          l.inertia(1, 1), l.inertia(1, 2), l.inertia(2, 2), l.first_moment(0), l.first_moment(1),
          l.first_moment(2), l.mass;
    }
    int at = 10 * N;
    t.segment(at, N) = viscous, at += N;
    if (extras.coulomb) t.segment(at, N) = coulomb, at += N;
    if (extras.armature) t.segment(at, N) = armature, at += N;
    if (extras.offset) t.segment(at, N) = offset, at += N;
    return t;
  }

  /// Inverse of to_theta.  Precondition: theta.size() == spatial_parameter_count(N, extras).
  template <typename Derived>
  static ChainParameters from_theta(const Eigen::MatrixBase<Derived>& theta,
                                    const RegressorExtras& extras) {
    ChainParameters p;
    for (int i = 0; i < N; ++i) {
      auto& l = p.links[static_cast<std::size_t>(i)];
      const int b = 10 * i;
      l.inertia << theta(b), theta(b + 1), theta(b + 2), theta(b + 1), theta(b + 3), theta(b + 4),
          theta(b + 2), theta(b + 4), theta(b + 5);
      l.first_moment << theta(b + 6), theta(b + 7), theta(b + 8);
      l.mass = theta(b + 9);
    }
    int at = 10 * N;
    p.viscous = theta.segment(at, N), at += N;
    if (extras.coulomb) p.coulomb = theta.segment(at, N), at += N;
    if (extras.armature) p.armature = theta.segment(at, N), at += N;
    if (extras.offset) p.offset = theta.segment(at, N), at += N;
    return p;
  }

  template <typename Other>
  [[nodiscard]] ChainParameters<Other, N> cast() const {
    ChainParameters<Other, N> o;
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      o.links[i].mass = Other(links[i].mass);
      o.links[i].first_moment = links[i].first_moment.template cast<Other>();
      o.links[i].inertia = links[i].inertia.template cast<Other>();
    }
    o.viscous = viscous.template cast<Other>();
    o.coulomb = coulomb.template cast<Other>();
    o.armature = armature.template cast<Other>();
    o.offset = offset.template cast<Other>();
    return o;
  }
};

template <typename Scalar, int N>
class SpatialChain {
 public:
  static_assert(N >= 1, "a chain has at least one joint");
  using Vec = Eigen::Matrix<Scalar, N, 1>;
  using Mat = Eigen::Matrix<Scalar, N, N>;
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
  using Params = ChainParameters<Scalar, N>;
  using scalar_type = Scalar;
  static constexpr int kJoints = N;
  static constexpr int kMaxParameters = 14 * N;
  /// n rows, up to 14n columns, no heap allocation.
  using Regressor = Eigen::Matrix<Scalar, N, Eigen::Dynamic, Eigen::ColMajor, N, kMaxParameters>;

  SpatialChain() = default;
  SpatialChain(const ChainGeometry<N>& geometry, const Params& params,
               const RegressorExtras& extras = {})
      : geo_(geometry), p_(params), extras_(extras) {}

  [[nodiscard]] const ChainGeometry<N>& geometry() const noexcept { return geo_; }
  [[nodiscard]] const Params& parameters() const noexcept { return p_; }
  [[nodiscard]] const RegressorExtras& extras() const noexcept { return extras_; }
  [[nodiscard]] int parameter_count() const noexcept { return spatial_parameter_count(N, extras_); }
  [[nodiscard]] std::vector<std::string> parameter_names() const {
    return spatial_parameter_names(N, extras_);
  }

  /// τ = B(q) q̈ + n(q, q̇) by recursive Newton–Euler.
  [[nodiscard]] Vec inverse_dynamics(const Vec& q, const Vec& dq, const Vec& ddq) const noexcept {
    Frames f;
    frames(q, f);
    Vec tau = newton_euler(f, dq, ddq, true);
    return tau + friction(dq) + p_.armature.cwiseProduct(ddq);
  }

  /// n = C(q, q̇) q̇ + g(q) + friction(q̇) (+ offset).
  [[nodiscard]] Vec bias(const Vec& q, const Vec& dq) const noexcept {
    Frames f;
    frames(q, f);
    return newton_euler(f, dq, Vec::Zero(), true) + friction(dq);
  }

  /// g(q) alone.
  [[nodiscard]] Vec gravity(const Vec& q) const noexcept {
    Frames f;
    frames(q, f);
    return newton_euler(f, Vec::Zero(), Vec::Zero(), true);
  }

  /// B(q) by the composite rigid body algorithm (armature on the diagonal).
  [[nodiscard]] Mat inertia(const Vec& q) const noexcept {
    Frames f;
    frames(q, f);
    Mat B;
    composite_inertia(f, B);
    return B;
  }

  /// cos q_i and sin q_i of every revolute joint (0 for a prismatic one), as
  /// the kinematics computes them.
  void joint_trig(const Vec& q, Vec& c, Vec& s) const noexcept {
    using std::cos;
    using std::sin;
    for (int i = 0; i < N; ++i) {
      const bool revolute = geo_.joints[static_cast<std::size_t>(i)].type == JointType::revolute;
      c(i) = revolute ? cos(q(i)) : Scalar(0);
      s(i) = revolute ? sin(q(i)) : Scalar(0);
    }
  }

  /// bias(q, q̇) with the joints' cos and sin given (joint_trig of q): the
  /// same numbers, without the trigonometry (the tuner's kept step terms).
  void bias_with_trig(const Vec& q, const Vec& c, const Vec& s, const Vec& dq,
                      Vec& n) const noexcept {
    Frames f;
    frames_from(q, c, s, f);
    n = newton_euler(f, dq, Vec::Zero(), true) + friction(dq);
  }

  /// B and n sharing the kinematics (the observer steps' fused form).
  void inertia_and_bias(const Vec& q, const Vec& dq, Mat& B, Vec& n) const noexcept {
    Frames f;
    frames(q, f);
    composite_inertia(f, B);
    n = newton_euler(f, dq, Vec::Zero(), true) + friction(dq);
  }

  /// B, n and Ḃ = Σ_k ∂B/∂q_k q̇_k (the momentum observer's form): Ḃ by one
  /// composite-rigid-body pass in dual numbers seeded with q̇ (exact, not a
  /// finite difference).
  void inertia_bias_and_rate(const Vec& q, const Vec& dq, Mat& B, Vec& n,
                             Mat& Bdot) const noexcept requires std::is_same_v<Scalar, double> {
    Frames f;
    frames(q, f);
    n = newton_euler(f, dq, Vec::Zero(), true) + friction(dq);
    // One CRBA pass in dual numbers gives B (the values) and Ḃ (the derivatives).
    const SpatialChain<Dual, N> dual(geo_, p_.template cast<Dual>());
    Eigen::Matrix<Dual, N, 1> qd;
    for (int i = 0; i < N; ++i) qd(i) = Dual(q(i), dq(i));
    const Eigen::Matrix<Dual, N, N> Bd = dual.inertia(qd);
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) B(r, c) = Bd(r, c).v, Bdot(r, c) = Bd(r, c).d;
  }

  /// The momentum observer's terms without forming Ḃ: n, p = B(q) q̇ and
  /// Ḃ q̇.  The last two are one Newton–Euler pass with q̇ as the
  /// acceleration, no velocity and no gravity, differentiated along q̇ in
  /// closed form: the frames' derivatives are q̇_i ∂R_i/∂q_i (revolute:
  /// [R e_y, −R e_x, 0]) or q̇_i R e_z (prismatic, on the origin), carried
  /// as (value, derivative) pairs of real vectors.  It gives
  /// d/dt [B(q) v]|_{v = q̇} = Ḃ q̇ exactly, in O(N) (the same as the dual
  /// composite-rigid-body pass's Ḃ q̇; test
  /// SpatialMomentumTerms.MatchBAndBdotOfTheCompositeRigidBodyPass).
  HOSMO_FLATTEN void momentum_terms(const Vec& q, const Vec& dq, Vec& n, Vec& p, Vec& Bdot_dq)
      const noexcept requires std::is_same_v<Scalar, double> {
    Frames f;
    frames(q, f);
    n = newton_euler(f, dq, Vec::Zero(), true) + friction(dq);
    // Frame derivatives along q̇: dR[i] = q̇_i ∂R_i/∂q_i, dp[i] likewise.
    std::array<Mat3, N> dR;
    std::array<Vec3, N> dp;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      if (geo_.joints[s].type == JointType::revolute) {
        dR[s].col(0) = dq(i) * f.R[s].col(1);
        dR[s].col(1) = -dq(i) * f.R[s].col(0);
        dR[s].col(2).setZero();
        dp[s].setZero();
      } else {
        dR[s].setZero();
        dp[s] = dq(i) * f.R[s].col(2);
      }
    }
    // Forward: angular acceleration al and linear acceleration a of each
    // frame (no velocity: q̇ is the acceleration here), value and derivative (_d).
    std::array<Vec3, N> al, al_d, a, a_d;
    Vec3 al0 = Vec3::Zero(), al1 = Vec3::Zero(), a0 = Vec3::Zero(), a1 = Vec3::Zero();
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Mat3& R = f.R[s];
      const Vec3 c0 = a0 + al0.cross(f.p[s]);
      const Vec3 c1 = a1 + al1.cross(f.p[s]) + al0.cross(dp[s]);
      Vec3 nal0 = R.transpose() * al0, nal1 = dR[s].transpose() * al0 + R.transpose() * al1;
      Vec3 na0 = R.transpose() * c0, na1 = dR[s].transpose() * c0 + R.transpose() * c1;
      if (geo_.joints[s].type == JointType::revolute)
        nal0(2) += dq(i);
      else
        na0(2) += dq(i);
      al0 = nal0, al1 = nal1, a0 = na0, a1 = na1;
      al[s] = al0, al_d[s] = al1, a[s] = a0, a_d[s] = a1;
    }
    // Backward: the wrenches, carried inward (value, derivative).
    Vec3 F0 = Vec3::Zero(), F1 = Vec3::Zero(), M0 = Vec3::Zero(), M1 = Vec3::Zero();
    for (int i = N - 1; i >= 0; --i) {
      const auto s = static_cast<std::size_t>(i);
      const LinkParameters<Scalar>& l = p_.links[s];
      const Vec3& h = l.first_moment;
      const Vec3 f0 = l.mass * a[s] + al[s].cross(h), f1 = l.mass * a_d[s] + al_d[s].cross(h);
      const Vec3 n0 = l.inertia * al[s] + h.cross(a[s]), n1 = l.inertia * al_d[s] + h.cross(a_d[s]);
      if (i + 1 < N) {
        const std::size_t c = s + 1;
        const Mat3& R = f.R[c];
        const Vec3 RF0 = R * F0, RF1 = dR[c] * F0 + R * F1;
        const Vec3 RM0 = R * M0, RM1 = dR[c] * M0 + R * M1;
        M0 = n0 + RM0 + f.p[c].cross(RF0);
        M1 = n1 + RM1 + dp[c].cross(RF0) + f.p[c].cross(RF1);
        F0 = f0 + RF0;
        F1 = f1 + RF1;
      } else {
        F0 = f0, F1 = f1, M0 = n0, M1 = n1;
      }
      const bool revolute = geo_.joints[s].type == JointType::revolute;
      p(i) = (revolute ? M0(2) : F0(2)) + p_.armature(i) * dq(i);
      Bdot_dq(i) = revolute ? M1(2) : F1(2);
    }
  }

  /// q̈ = B⁻¹ (τ − n), by an LDLᵀ of B.
  [[nodiscard]] Vec forward_dynamics(const Vec& q, const Vec& dq, const Vec& tau) const noexcept {
    Mat B;
    Vec n;
    inertia_and_bias(q, dq, B, n);
    return Eigen::LDLT<Mat>(B).solve(tau - n);
  }

  /// Φ with Φ θ = inverse_dynamics for θ = parameters().to_theta(extras()).
  void regressor(const Vec& q, const Vec& dq, const Vec& ddq, Regressor& Phi) const noexcept {
    using std::tanh;
    Frames f;
    frames(q, f);
    Kinematics k;
    kinematics(f, dq, ddq, true, k);
    Phi.setZero(N, parameter_count());
    // Every frame in the base: R0[i], its origin o[i]; joint j's axis z_j
    // and o_j × z_j, so that a wrench (F, M about the base origin) acts on
    // joint j as z_j·M + (o_j × z_j)·F (revolute) or z_j·F (prismatic).
    std::array<Mat3, N> R0;
    std::array<Vec3, N> o;
    Eigen::Matrix<Scalar, N, 3> Zm, Zf;
    for (int i = 0; i < N; ++i) {
      const auto u = static_cast<std::size_t>(i);
      if (i == 0) {
        R0[u] = f.R[u];
        o[u] = f.p[u];
      } else {
        R0[u] = R0[u - 1] * f.R[u];
        o[u] = o[u - 1] + R0[u - 1] * f.p[u];
      }
      const Vec3 z = R0[u].col(2);
      if (geo_.joints[u].type == JointType::revolute) {
        Zm.row(i) = z.transpose();
        Zf.row(i) = o[u].cross(z).transpose();
      } else {
        Zm.row(i).setZero();
        Zf.row(i) = z.transpose();
      }
    }
    for (int i = 0; i < N; ++i) {
      // Wrench at frame i's origin per unit of each of link i's parameters.
      Eigen::Matrix<Scalar, 3, 10> F = Eigen::Matrix<Scalar, 3, 10>::Zero();
      Eigen::Matrix<Scalar, 3, 10> M = Eigen::Matrix<Scalar, 3, 10>::Zero();
      const Vec3& w = k.w[i];
      const Vec3& dw = k.dw[i];
      const Vec3& a = k.a[i];
      // n = I ω̇ + ω × (I ω) + h × a ;  f = m a + ω̇ × h + ω × (ω × h)
      const Eigen::Matrix<Scalar, 3, 6> Kdw = lin(dw), Kw = lin(w);
      M.template leftCols<6>() = Kdw + skew(w) * Kw;
      M.template middleCols<3>(6) = -skew(a);
      F.template middleCols<3>(6) = skew(dw) + skew(w) * skew(w);
      F.col(9) = a;
      // In the base frame, the moment about the base origin; then onto
      // every joint j ≤ i at once.
      const auto u = static_cast<std::size_t>(i);
      const Eigen::Matrix<Scalar, 3, 10> F0 = R0[u] * F;
      const Eigen::Matrix<Scalar, 3, 10> M0 = R0[u] * M + skew(o[u]) * F0;
      for (int j = 0; j <= i; ++j)
        Phi.template block<1, 10>(j, 10 * i) = Zm.row(j) * M0 + Zf.row(j) * F0;
    }
    int at = 10 * N;
    for (int i = 0; i < N; ++i) Phi(i, at + i) = dq(i);
    at += N;
    if (extras_.coulomb) {
      for (int i = 0; i < N; ++i) Phi(i, at + i) = tanh(dq(i) / Scalar(geo_.coulomb_velocity));
      at += N;
    }
    if (extras_.armature) {
      for (int i = 0; i < N; ++i) Phi(i, at + i) = ddq(i);
      at += N;
    }
    if (extras_.offset) {
      for (int i = 0; i < N; ++i) Phi(i, at + i) = Scalar(1);
      at += N;
    }
  }

  /// Position and rotation of the flange (frame N moved by the tip transform) in the base frame.
  void flange(const Vec& q, Mat3& R, Vec3& p) const noexcept {
    Frames f;
    frames(q, f);
    R = Mat3::Identity();
    p = Vec3::Zero();
    for (int i = 0; i < N; ++i) {
      p += R * f.p[i];
      R = R * f.R[i];
    }
    p += R * geo_.tip_p.template cast<Scalar>();
    R = R * geo_.tip_R.template cast<Scalar>();
  }

 private:
  /// R[i]: rotation of frame i in frame i−1; p[i]: origin of frame i in frame i−1.
  struct Frames {
    std::array<Mat3, N> R;
    std::array<Vec3, N> p;
  };
  /// Angular velocity, angular and linear acceleration of each frame, in it.
  struct Kinematics {
    std::array<Vec3, N> w, dw, a;
  };

  static Mat3 skew(const Vec3& v) noexcept {
    Mat3 S;
    S << Scalar(0), -v(2), v(1), v(2), Scalar(0), -v(0), -v(1), v(0), Scalar(0);
    return S;
  }
  /// I(params) w = lin(w) · (XX, XY, XZ, YY, YZ, ZZ).
  static Eigen::Matrix<Scalar, 3, 6> lin(const Vec3& w) noexcept {
    Eigen::Matrix<Scalar, 3, 6> K = Eigen::Matrix<Scalar, 3, 6>::Zero();
    K(0, 0) = w(0), K(0, 1) = w(1), K(0, 2) = w(2);
    K(1, 1) = w(0), K(1, 3) = w(1), K(1, 4) = w(2);
    K(2, 2) = w(0), K(2, 4) = w(1), K(2, 5) = w(2);
    return K;
  }

  /// A x for a 3 × 3 A, inlined: Eigen's kernel for this product was an
  /// out-of-line call, 6 % of a 7-joint replay (docs/benchmarks.md).  For
  /// doubles it sums in the order Eigen 3.4's kernel does with SSE2 (rows 0
  /// and 1 as (p0 + p1) + p2, row 2 as p0 + (p1 + p2)), so the results are
  /// Eigen's to the last bit (the verb digests and the Panda outputs were
  /// compared); other scalars (ceres::Jet) keep Eigen's product.
  static Vec3 mv(const Mat3& A, const Vec3& x) noexcept {
    if constexpr (std::is_same_v<Scalar, double>) {
      Vec3 r;
      r(0) = (A(0, 0) * x(0) + A(0, 1) * x(1)) + A(0, 2) * x(2);
      r(1) = (A(1, 0) * x(0) + A(1, 1) * x(1)) + A(1, 2) * x(2);
      r(2) = A(2, 0) * x(0) + (A(2, 1) * x(1) + A(2, 2) * x(2));
      return r;
    } else {
      return A * x;
    }
  }

  /// Joint i's frame from q_i and, for a revolute joint, cos q_i and sin q_i.
  void joint_frame(int i, const Scalar& qi, const Scalar& ct, const Scalar& st,
                   Frames& f) const noexcept {
    const auto s = static_cast<std::size_t>(i);
    const ChainJoint& j = geo_.joints[s];
    Mat3& R = f.R[s];
    Vec3& p = f.p[s];
    p = j.p.template cast<Scalar>();
    if (j.type == JointType::revolute) {
      for (int r = 0; r < 3; ++r) {
        R(r, 0) = j.R(r, 0) * ct + j.R(r, 1) * st;
        R(r, 1) = j.R(r, 1) * ct - j.R(r, 0) * st;
        R(r, 2) = Scalar(j.R(r, 2));
      }
    } else {
      R = j.R.template cast<Scalar>();
      for (int r = 0; r < 3; ++r) p(r) += j.R(r, 2) * qi;
    }
  }

  // The deployed step takes each joint's cos and sin in place (through
  // joint_trig's arrays, an A/B run of the momentum step was 4 % slower);
  // the tuner's kept terms give them.  Both give the same frames.
  HOSMO_FLATTEN void frames(const Vec& q, Frames& f) const noexcept {
    using std::cos;
    using std::sin;
    for (int i = 0; i < N; ++i) {
      if (geo_.joints[static_cast<std::size_t>(i)].type == JointType::revolute)
        joint_frame(i, q(i), cos(q(i)), sin(q(i)), f);
      else
        joint_frame(i, q(i), Scalar(0), Scalar(0), f);
    }
  }

  /// frames() with cos q_i and sin q_i given (joint_trig): the same frames.
  void frames_from(const Vec& q, const Vec& c, const Vec& sn, Frames& f) const noexcept {
    for (int i = 0; i < N; ++i) joint_frame(i, q(i), c(i), sn(i), f);
  }

  HOSMO_FLATTEN void kinematics(const Frames& f, const Vec& dq, const Vec& ddq, bool with_gravity,
                                Kinematics& k) const noexcept {
    Vec3 w = Vec3::Zero(), dw = Vec3::Zero();
    Vec3 a = with_gravity ? Vec3((-geo_.gravity).template cast<Scalar>()) : Vec3::Zero();
    const Vec3 z(Scalar(0), Scalar(0), Scalar(1));
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      const Mat3 Rt = f.R[s].transpose();
      const Vec3 a_i = mv(Rt, a + dw.cross(f.p[s]) + w.cross(w.cross(f.p[s])));
      if (geo_.joints[s].type == JointType::revolute) {
        const Vec3 w_in = mv(Rt, w);
        w = w_in + dq(i) * z;
        dw = mv(Rt, dw) + w_in.cross(dq(i) * z) + ddq(i) * z;
        a = a_i;
      } else {
        w = mv(Rt, w);
        dw = mv(Rt, dw);
        a = a_i + Scalar(2) * w.cross(dq(i) * z) + ddq(i) * z;
      }
      k.w[s] = w, k.dw[s] = dw, k.a[s] = a;
    }
  }

  /// Rigid-body joint torques (no friction, no armature).
  HOSMO_FLATTEN Vec newton_euler(const Frames& f, const Vec& dq, const Vec& ddq,
                                 bool with_gravity) const noexcept {
    Kinematics k;
    kinematics(f, dq, ddq, with_gravity, k);
    Vec tau;
    Vec3 F = Vec3::Zero(), M = Vec3::Zero();
    for (int i = N - 1; i >= 0; --i) {
      const auto s = static_cast<std::size_t>(i);
      const LinkParameters<Scalar>& l = p_.links[s];
      const Vec3& w = k.w[s];
      const Vec3& dw = k.dw[s];
      const Vec3& a = k.a[s];
      const Vec3& h = l.first_moment;
      const Vec3 f_i = l.mass * a + dw.cross(h) + w.cross(w.cross(h));
      const Vec3 n_i = mv(l.inertia, dw) + w.cross(mv(l.inertia, w)) + h.cross(a);
      if (i + 1 < N) {  // the child's wrench, carried into this frame
        const Vec3 RF = mv(f.R[s + 1], F);
        M = n_i + mv(f.R[s + 1], M) + f.p[s + 1].cross(RF);
        F = f_i + RF;
      } else {
        F = f_i, M = n_i;
      }
      tau(i) = geo_.joints[s].type == JointType::revolute ? M(2) : F(2);
    }
    return tau;
  }

  /// CRBA: composite (m, h, I) of links i..N in frame i; column i of B from
  /// the wrench that a unit q̈_i needs, carried to every joint j ≤ i.
  HOSMO_FLATTEN void composite_inertia(const Frames& f, Mat& B) const noexcept {
    std::array<LinkParameters<Scalar>, N> c = p_.links;
    for (int i = N - 1; i >= 1; --i) {
      // Link i's composite, expressed in frame i−1 about its origin.
      const auto s = static_cast<std::size_t>(i);
      const Mat3& R = f.R[s];
      const Vec3& p = f.p[s];
      const Scalar m = c[s].mass;
      const Vec3 h = R * c[s].first_moment;
      const Mat3 I = R * c[s].inertia * R.transpose();
      const Mat3 P = skew(p), H = skew(h);
      auto& parent = c[s - 1];
      parent.mass += m;
      parent.first_moment += h + m * p;
      // parent.inertia += I − H P − P H − m P P, without the products' zero
      // terms: entry (r, c) of a product of two skew matrices has one
      // nonzero term off the diagonal (k = 3 − r − c) and two on it, so the
      // sums are the full products' to the last bit.
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) {
          Scalar hp, ph, pp;
          if (r != k) {
            const int j = 3 - r - k;
            hp = H(r, j) * P(j, k);
            ph = P(r, j) * H(j, k);
            pp = (m * P(r, j)) * P(j, k);
          } else {
            const int j1 = r == 0 ? 1 : 0, j2 = r == 2 ? 1 : 2;
            hp = H(r, j1) * P(j1, r) + H(r, j2) * P(j2, r);
            ph = P(r, j1) * H(j1, r) + P(r, j2) * H(j2, r);
            pp = (m * P(r, j1)) * P(j1, r) + (m * P(r, j2)) * P(j2, r);
          }
          parent.inertia(r, k) += ((I(r, k) - hp) - ph) - pp;
        }
    }
    const Vec3 z(Scalar(0), Scalar(0), Scalar(1));
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      Vec3 F, M;
      if (geo_.joints[s].type == JointType::revolute) {
        F = z.cross(c[s].first_moment);
        M = c[s].inertia * z;
      } else {
        F = c[s].mass * z;
        M = c[s].first_moment.cross(z);
      }
      for (int j = i; j >= 0; --j) {
        B(j, i) =
            geo_.joints[static_cast<std::size_t>(j)].type == JointType::revolute ? M(2) : F(2);
        B(i, j) = B(j, i);
        if (j == 0) break;
        const auto t = static_cast<std::size_t>(j);
        F = f.R[t] * F;
        M = f.R[t] * M + f.p[t].cross(F);
      }
    }
    B.diagonal() += p_.armature;
  }

  Vec friction(const Vec& dq) const noexcept {
    using std::tanh;
    Vec out = p_.viscous.cwiseProduct(dq) + p_.offset;
    for (int i = 0; i < N; ++i)
      if (p_.coulomb(i) != Scalar(0))
        out(i) += p_.coulomb(i) * tanh(dq(i) / Scalar(geo_.coulomb_velocity));
    return out;
  }

  ChainGeometry<N> geo_{};
  Params p_{};
  RegressorExtras extras_{};
};

// Instantiated once, in src/core/spatial_chain.cpp, for double and 1..7
// joints: users of these do not compile the recursions again.
extern template class SpatialChain<double, 1>;
extern template class SpatialChain<double, 2>;
extern template class SpatialChain<double, 3>;
extern template class SpatialChain<double, 4>;
extern template class SpatialChain<double, 5>;
extern template class SpatialChain<double, 6>;
extern template class SpatialChain<double, 7>;

}  // namespace hosmo

#undef HOSMO_FLATTEN
