/// @file
/// Planar n-link revolute arm: inertia B(q), bias n(q, q̇), inverse and forward
/// dynamics, Coriolis matrix and the parameter-linear regressor τ = Φ(q, q̇, q̈) θ.
///
/// Conventions (docs/model.md, ARCHITECTURE.md): relative joint angles, q = 0
/// puts every link along +x, gravity acts along −y.  Link k has length l_k,
/// its centre of mass lies on the link axis.  The model is written in the
/// *base* parameters that the dynamics actually depend on:
///
///  - I_k = J_k + m_k b_k² + (Σ_{i>k} m_i) l_k²   inertia of link k and of the
///    masses beyond it lumped at joint k+1, about joint k;
///  - Γ_k = Σ_{i≥k} I_i                           (inertia sums from the tip);
///  - μ_k = m_k b_k + (Σ_{i>k} m_i) l_k           first moment (kg·m);
///  - F_v,k viscous friction; optional Coulomb F_c,k, armature I_a,k, offset o_k.
///
/// The parameter vector θ is ordered [Γ_n … Γ_1, μ_1 … μ_n, F_v,1 … F_v,n,
/// (F_c), (I_a), (o)]; for n = 3 without extras this is exactly the paper's
/// Table I: γ1 = Γ_3, γ2 = Γ_2, γ3 = Γ_1, γ4..γ6 = μ_1..μ_3, γ7..γ9 = F_v.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

namespace hosmo {

/// Optional regressor columns, appended in this fixed order: Coulomb and
/// offset are n wide; armature is n − 1 wide (joints 2..n), because joint 1's
/// armature adds to B11 exactly as Γ1 does and is folded into Γ1.
struct RegressorExtras {
  bool coulomb = false;   ///< F_c,k · tanh(q̇_k / v_c): smooth Coulomb friction
  bool armature = false;  ///< I_a,k · q̈_k, k ≥ 2: rotor inertia reflected on joint k
  bool offset = false;    ///< o_k: constant torque offset on joint k

  /// Number of enabled extra blocks (0..3).
  [[nodiscard]] constexpr int blocks() const noexcept {
    return int(coulomb) + int(armature) + int(offset);
  }
  friend constexpr bool operator==(const RegressorExtras&, const RegressorExtras&) = default;
};

/// Geometry and environment of a planar arm: what is known, not identified.
template <int N>
struct ArmGeometry {
  static_assert(N >= 2, "a planar arm has at least two links");
  Eigen::Matrix<double, N, 1> length = Eigen::Matrix<double, N, 1>::Ones();  ///< l_k (m), > 0
  double gravity = 9.81;           ///< g0 (m/s²), acts along −y
  double coulomb_velocity = 0.01;  ///< v_c (rad/s) of the smooth sign tanh(q̇/v_c), > 0
};

/// Physical description of one link (used for simulation and tests).
struct LinkInertial {
  double mass = 0.0;     ///< m_k (kg), ≥ 0
  double com = 0.0;      ///< b_k (m): centre of mass along the link from joint k
  double inertia = 0.0;  ///< J_k (kg·m²) about the centre of mass, ≥ 0
};

/// Base (identifiable) parameters of a planar n-link arm, in joint order.
template <typename Scalar, int N>
struct ArmParameters {
  using Vec = Eigen::Matrix<Scalar, N, 1>;
  Vec inertia_sum = Vec::Zero();   ///< Γ_k = Σ_{i≥k} I_i (kg·m²)
  Vec first_moment = Vec::Zero();  ///< μ_k (kg·m)
  Vec viscous = Vec::Zero();       ///< F_v,k (N·m·s/rad)
  Vec coulomb = Vec::Zero();       ///< F_c,k (N·m); used only when nonzero
  Vec armature = Vec::Zero();      ///< I_a,k (kg·m²)
  Vec offset = Vec::Zero();        ///< o_k (N·m)

  /// Number of entries of θ for these extras: 3n + n·(extra blocks), less one
  /// with armature (joint 1's is part of Γ1).
  static constexpr int size(const RegressorExtras& extras) noexcept {
    return N * (3 + extras.blocks()) - (extras.armature ? 1 : 0);
  }

  /// θ in Table I order (see the file comment).  Disabled extras are omitted.
  [[nodiscard]] Eigen::Matrix<Scalar, Eigen::Dynamic, 1> to_theta(
      const RegressorExtras& extras) const {
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> theta(size(extras));
    for (int k = 0; k < N; ++k) theta(k) = inertia_sum(N - 1 - k);
    theta(N - 1) += armature(0);  // I_a,1 acts exactly like Γ1
    theta.segment(N, N) = first_moment;
    theta.segment(2 * N, N) = viscous;
    int at = 3 * N;
    if (extras.coulomb) theta.segment(at, N) = coulomb, at += N;
    if (extras.armature) theta.segment(at, N - 1) = armature.tail(N - 1), at += N - 1;
    if (extras.offset) theta.segment(at, N) = offset, at += N;
    return theta;
  }

  /// Inverse of to_theta.  Precondition: theta.size() == size(extras).
  template <typename Derived>
  static ArmParameters from_theta(const Eigen::MatrixBase<Derived>& theta,
                                  const RegressorExtras& extras) {
    ArmParameters p;
    for (int k = 0; k < N; ++k) p.inertia_sum(N - 1 - k) = theta(k);
    p.first_moment = theta.segment(N, N);
    p.viscous = theta.segment(2 * N, N);
    int at = 3 * N;
    if (extras.coulomb) p.coulomb = theta.segment(at, N), at += N;
    if (extras.armature) p.armature.tail(N - 1) = theta.segment(at, N - 1), at += N - 1;
    if (extras.offset) p.offset = theta.segment(at, N), at += N;
    return p;
  }

  /// I_k = Γ_k − Γ_{k+1}: the per-link inertia about its joint.
  [[nodiscard]] Vec link_inertia() const {
    Vec I;
    for (int k = 0; k < N; ++k)
      I(k) = inertia_sum(k) - (k + 1 < N ? inertia_sum(k + 1) : Scalar(0));
    return I;
  }

  /// Cast to another scalar type (double → ceres::Jet, say).
  template <typename Other>
  [[nodiscard]] ArmParameters<Other, N> cast() const {
    ArmParameters<Other, N> o;
    o.inertia_sum = inertia_sum.template cast<Other>();
    o.first_moment = first_moment.template cast<Other>();
    o.viscous = viscous.template cast<Other>();
    o.coulomb = coulomb.template cast<Other>();
    o.armature = armature.template cast<Other>();
    o.offset = offset.template cast<Other>();
    return o;
  }
};

/// Base parameters from physical link data (no friction).  A point mass
/// `payload` at the tip of the last link may be added.
template <int N>
ArmParameters<double, N> base_parameters(const ArmGeometry<N>& geo,
                                         const std::array<LinkInertial, N>& links,
                                         double payload = 0.0) {
  ArmParameters<double, N> p;
  Eigen::Matrix<double, N, 1> I;
  double beyond = payload;  // mass lumped at joint k+1: Σ_{i>k} m_i + payload
  for (int k = N - 1; k >= 0; --k) {
    const auto& L = links[static_cast<std::size_t>(k)];
    I(k) = L.inertia + L.mass * L.com * L.com + beyond * geo.length(k) * geo.length(k);
    p.first_moment(k) = L.mass * L.com + beyond * geo.length(k);
    beyond += L.mass;
  }
  double acc = 0.0;
  for (int k = N - 1; k >= 0; --k) p.inertia_sum(k) = (acc += I(k));
  return p;
}

/// Names of θ's entries in order: gamma1..gamma{3n} (Table I generalised),
/// then fc1..fcn (Coulomb), ia2..ian (armature; joint 1's is part of Γ1),
/// off1..offn (offset).
/// Appends PREFIXfirst..PREFIXn (one name per joint).
inline void append_joint_names(std::vector<std::string>& names, const char* prefix, int first,
                               int n) {
  for (int i = first; i <= n; ++i) names.push_back(prefix + std::to_string(i));
}

/// Appends the enabled extras' names in their fixed order: fc*, ia* (from
/// joint `first_armature`), off*.  Shared by every model family.
inline void append_extra_names(std::vector<std::string>& names, const RegressorExtras& extras,
                               int first_armature, int n) {
  if (extras.coulomb) append_joint_names(names, "fc", 1, n);
  if (extras.armature) append_joint_names(names, "ia", first_armature, n);
  if (extras.offset) append_joint_names(names, "off", 1, n);
}

inline std::vector<std::string> planar_parameter_names(int n, const RegressorExtras& extras) {
  std::vector<std::string> names;
  append_joint_names(names, "gamma", 1, 3 * n);
  append_extra_names(names, extras, 2, n);
  return names;
}

/// Planar n-link arm model, templated on the scalar so that autodiff types
/// (ceres::Jet) pass through.  All member functions are allocation-free for
/// fixed N; none throws.
template <typename Scalar, int N>
class PlanarArm {
 public:
  static_assert(N >= 2, "a planar arm has at least two links");
  using Vec = Eigen::Matrix<Scalar, N, 1>;
  using Mat = Eigen::Matrix<Scalar, N, N>;
  using Params = ArmParameters<Scalar, N>;
  using scalar_type = Scalar;
  static constexpr int kJoints = N;
  /// Regressor type: n rows, up to 6n columns, no heap allocation.
  using Regressor = Eigen::Matrix<Scalar, N, Eigen::Dynamic, Eigen::ColMajor, N, 6 * N>;

  PlanarArm() = default;
  PlanarArm(const ArmGeometry<N>& geometry, const Params& params,
            const RegressorExtras& extras = {})
      : geo_(geometry), p_(params), extras_(extras) {}

  /// Which extra regressor columns θ has (the model interface's parameter set).
  [[nodiscard]] const RegressorExtras& extras() const noexcept { return extras_; }
  [[nodiscard]] int parameter_count() const noexcept { return Params::size(extras_); }
  [[nodiscard]] std::vector<std::string> parameter_names() const {
    return planar_parameter_names(N, extras_);
  }
  /// Φ(q, q̇, q̈) for this model's extras (see the static form below).
  void regressor(const Vec& q, const Vec& dq, const Vec& ddq, Regressor& Phi) const noexcept {
    regressor(geo_, extras_, q, dq, ddq, Phi);
  }

  [[nodiscard]] const ArmGeometry<N>& geometry() const noexcept { return geo_; }
  [[nodiscard]] const Params& parameters() const noexcept { return p_; }
  void set_parameters(const Params& p) noexcept { p_ = p; }

  /// Inertia matrix B(q), symmetric.
  [[nodiscard]] Mat inertia(const Vec& q) const noexcept { return inertia(trig(q)); }

  /// B(q) and n(q, q̇) together, sharing the trigonometry (the observer's need).
  void inertia_and_bias(const Vec& q, const Vec& dq, Mat& B, Vec& n) const noexcept {
    const Trig t = trig(q);
    B = inertia(t);
    n = bias(t, dq);
  }

  /// Gravity torque g(q).
  [[nodiscard]] Vec gravity(const Vec& q) const noexcept {
    const Trig t = trig(q);
    Vec Q;
    for (int k = 0; k < N; ++k) Q(k) = Scalar(geo_.gravity) * p_.first_moment(k) * t.c(k);
    return suffix_sum(Q);
  }

  /// Friction and offset torque: F_v q̇ + F_c tanh(q̇/v_c) + o.
  [[nodiscard]] Vec friction(const Vec& dq) const noexcept {
    using std::tanh;
    Vec f;
    for (int i = 0; i < N; ++i) {
      f(i) = p_.viscous(i) * dq(i) + p_.offset(i);
      // For double, skip tanh when there is no Coulomb term (hot path); other
      // scalars (autodiff) always keep it so derivatives in F_c survive.
      if (!std::is_same_v<Scalar, double> || p_.coulomb(i) != Scalar(0))
        f(i) += p_.coulomb(i) * tanh(dq(i) / Scalar(geo_.coulomb_velocity));
    }
    return f;
  }
  /// Centripetal and Coriolis torque C(q, q̇) q̇.
  [[nodiscard]] Vec coriolis(const Vec& q, const Vec& dq) const noexcept {
    const Trig t = trig(q);
    const Vec w = absolute(dq);
    Vec Q = Vec::Zero();
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < k; ++j) {
        const Scalar c = Scalar(geo_.length(j)) * p_.first_moment(k);
        Q(j) -= c * w(k) * w(k) * t.sd(j, k);
        Q(k) += c * w(j) * w(j) * t.sd(j, k);
      }
    return suffix_sum(Q);
  }

  /// n(q, q̇) = C(q, q̇) q̇ + g(q) + friction: everything but B(q) q̈.
  /// @note eq. (1): τ = B(q) q̈ + n(q, q̇).
  [[nodiscard]] Vec bias(const Vec& q, const Vec& dq) const noexcept { return bias(trig(q), dq); }

  /// Inverse dynamics τ = B(q) q̈ + n(q, q̇).
  [[nodiscard]] Vec inverse_dynamics(const Vec& q, const Vec& dq, const Vec& ddq) const noexcept {
    const Trig t = trig(q);
    return inertia(t) * ddq + bias(t, dq);
  }

  /// Forward dynamics q̈ = B(q)⁻¹ (τ − n(q, q̇)).  Precondition: B(q) positive definite.
  [[nodiscard]] Vec forward_dynamics(const Vec& q, const Vec& dq, const Vec& tau) const noexcept {
    const Trig t = trig(q);
    return inertia(t).llt().solve(tau - bias(t, dq));
  }

  /// ∂B/∂q_m (m zero-based).
  [[nodiscard]] Mat inertia_derivative(const Vec& q, int m) const noexcept {
    const Trig t = trig(q);
    Mat D = Mat::Zero();
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < k; ++j)
        if (j < m && m <= k) {  // ∂(φ_k − φ_j)/∂q_m = 1 exactly for j < m ≤ k
          D(j, k) = -Scalar(geo_.length(j)) * p_.first_moment(k) * t.sd(j, k);
          D(k, j) = D(j, k);
        }
    return suffix_sum2(D);
  }

  /// Ḃ(q, q̇) = Σ_m q̇_m ∂B/∂q_m in one pass (what the momentum observer needs).
  [[nodiscard]] Mat inertia_rate(const Vec& q, const Vec& dq) const noexcept {
    return inertia_rate(trig(q), dq);
  }

  /// B(q), n(q, q̇) and Ḃ(q, q̇) from one evaluation of the trigonometry (the
  /// momentum observer's step); the same numbers as the three calls.
  void inertia_bias_and_rate(const Vec& q, const Vec& dq, Mat& B, Vec& n,
                             Mat& Bdot) const noexcept {
    const Trig t = trig(q);
    B = inertia(t);
    n = bias(t, dq);
    Bdot = inertia_rate(t, dq);
  }

 private:
  struct Trig;
  [[nodiscard]] Mat inertia_rate(const Trig& t, const Vec& dq) const noexcept {
    const Vec w = absolute(dq);
    Mat D = Mat::Zero();
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < k; ++j) {
        // d/dt [l_j μ_k cos(φ_k − φ_j)] = −l_j μ_k sin(φ_k − φ_j) (φ̇_k − φ̇_j)
        D(j, k) = -Scalar(geo_.length(j)) * p_.first_moment(k) * t.sd(j, k) * (w(k) - w(j));
        D(k, j) = D(j, k);
      }
    return suffix_sum2(D);
  }

 public:
  /// Coriolis matrix C(q, q̇) from the Christoffel symbols of B, so that
  /// Ḃ − 2C is skew-symmetric and C q̇ equals coriolis(q, q̇).
  [[nodiscard]] Mat coriolis_matrix(const Vec& q, const Vec& dq) const noexcept {
    std::array<Mat, N> dB;
    for (int m = 0; m < N; ++m) dB[static_cast<std::size_t>(m)] = inertia_derivative(q, m);
    Mat C = Mat::Zero();
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j)
        for (int k = 0; k < N; ++k)
          C(i, j) +=
              Scalar(0.5) *
              (dB[static_cast<std::size_t>(k)](i, j) + dB[static_cast<std::size_t>(j)](i, k) -
               dB[static_cast<std::size_t>(i)](j, k)) *
              dq(k);
    return C;
  }

  /// Kinetic energy ½ q̇ᵀ B(q) q̇.
  [[nodiscard]] Scalar kinetic_energy(const Vec& q, const Vec& dq) const noexcept {
    return Scalar(0.5) * dq.dot(inertia(q) * dq);
  }

  /// Potential energy g0 Σ μ_k sin φ_k (zero with every link along +x).
  [[nodiscard]] Scalar potential_energy(const Vec& q) const noexcept {
    const Trig t = trig(q);
    Scalar U(0);
    for (int k = 0; k < N; ++k) U += Scalar(geo_.gravity) * p_.first_moment(k) * t.s(k);
    return U;
  }

  /// Regressor Φ(q, q̇, q̈) with τ = Φ θ, θ = Params::to_theta(extras).
  /// @note eq. (27): Y = Φ θ + V, one block of n rows per sample.
  static void regressor(const ArmGeometry<N>& geo, const RegressorExtras& extras, const Vec& q,
                        const Vec& dq, const Vec& ddq, Regressor& Phi) noexcept {
    using std::tanh;
    const Trig t = trig(q);
    const Vec w = absolute(dq);
    const Vec a = absolute(ddq);
    Phi.setZero(N, Params::size(extras));
    // Columns of the link inertias I_k in φ-space are e_k φ̈_k; after the
    // suffix sum, joint i ≤ k sees φ̈_k.  Γ_k = I_k + Γ_{k+1} ⇒
    // col(Γ_k) = col(I_k) − col(I_{k−1}).
    for (int k = 0; k < N; ++k) {
      const int col = N - 1 - k;  // Γ_{k+1} (1-based) sits at column n−1−k
      for (int i = 0; i < N; ++i) {
        Scalar v(0);
        if (i <= k) v += a(k);
        if (k >= 1 && i <= k - 1) v -= a(k - 1);
        Phi(i, col) = v;
      }
    }
    // First moments μ_k.
    for (int k = 0; k < N; ++k) {
      Vec Q = Vec::Zero();
      Q(k) = Scalar(geo.gravity) * t.c(k);
      for (int j = 0; j < k; ++j) {
        const Scalar lj(geo.length(j));
        Q(k) += lj * (a(j) * t.cd(j, k) + w(j) * w(j) * t.sd(j, k));
        Q(j) += lj * (a(k) * t.cd(j, k) - w(k) * w(k) * t.sd(j, k));
      }
      Phi.col(N + k) = suffix_sum(Q);
    }
    for (int i = 0; i < N; ++i) Phi(i, 2 * N + i) = dq(i);
    int at = 3 * N;
    if (extras.coulomb) {
      for (int i = 0; i < N; ++i) Phi(i, at + i) = tanh(dq(i) / Scalar(geo.coulomb_velocity));
      at += N;
    }
    if (extras.armature) {
      for (int i = 1; i < N; ++i) Phi(i, at + i - 1) = ddq(i);
      at += N - 1;
    }
    if (extras.offset) {
      for (int i = 0; i < N; ++i) Phi(i, at + i) = Scalar(1);
      at += N;
    }
  }

 private:
  /// Cosines and sines of absolute angles and of their pairwise differences.
  struct Trig {
    Vec cos_abs, sin_abs;
    Mat cos_diff, sin_diff;  // (j, k), j < k: cos/sin(φ_k − φ_j)
    const Scalar& c(int k) const { return cos_abs(k); }
    const Scalar& s(int k) const { return sin_abs(k); }
    const Scalar& cd(int j, int k) const { return cos_diff(j, k); }
    const Scalar& sd(int j, int k) const { return sin_diff(j, k); }
  };

  static Trig trig(const Vec& q) noexcept {
    using std::cos;
    using std::sin;
    Trig t;
    Scalar phi(0);
    for (int k = 0; k < N; ++k) {
      phi += q(k);
      t.cos_abs(k) = cos(phi);
      t.sin_abs(k) = sin(phi);
    }
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < k; ++j) {
        // cos(φ_k − φ_j) = c_k c_j + s_k s_j, sin(φ_k − φ_j) = s_k c_j − c_k s_j
        t.cos_diff(j, k) = t.cos_abs(k) * t.cos_abs(j) + t.sin_abs(k) * t.sin_abs(j);
        t.sin_diff(j, k) = t.sin_abs(k) * t.cos_abs(j) - t.cos_abs(k) * t.sin_abs(j);
      }
    return t;
  }

  Mat inertia(const Trig& t) const noexcept {
    const Vec I = p_.link_inertia();
    Mat Bphi;  // in absolute angles φ
    for (int k = 0; k < N; ++k) {
      Bphi(k, k) = I(k);
      for (int j = 0; j < k; ++j) {
        Bphi(j, k) = Scalar(geo_.length(j)) * p_.first_moment(k) * t.cd(j, k);
        Bphi(k, j) = Bphi(j, k);
      }
    }
    Mat B = suffix_sum2(Bphi);
    B.diagonal() += p_.armature;
    return B;
  }

  Vec bias(const Trig& t, const Vec& dq) const noexcept {
    const Vec w = absolute(dq);
    Vec Q;
    for (int k = 0; k < N; ++k) Q(k) = Scalar(geo_.gravity) * p_.first_moment(k) * t.c(k);
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < k; ++j) {
        const Scalar c = Scalar(geo_.length(j)) * p_.first_moment(k);
        Q(j) -= c * w(k) * w(k) * t.sd(j, k);
        Q(k) += c * w(j) * w(j) * t.sd(j, k);
      }
    return suffix_sum(Q) + friction(dq);
  }

  /// φ̇ = S q̇ (cumulative sum): absolute angular rates.
  static Vec absolute(const Vec& x) noexcept {
    Vec y;
    Scalar acc(0);
    for (int k = 0; k < N; ++k) y(k) = (acc += x(k));
    return y;
  }

  /// Sᵀ Q: τ_i = Σ_{k≥i} Q_k.
  static Vec suffix_sum(const Vec& Q) noexcept {
    Vec y;
    Scalar acc(0);
    for (int k = N - 1; k >= 0; --k) y(k) = (acc += Q(k));
    return y;
  }

  /// Sᵀ M S: M_q(a, b) = Σ_{j≥a, k≥b} M_φ(j, k).
  static Mat suffix_sum2(const Mat& M) noexcept {
    Mat R = M;
    for (int a = N - 2; a >= 0; --a) R.row(a) += R.row(a + 1);
    for (int b = N - 2; b >= 0; --b) R.col(b) += R.col(b + 1);
    return R;
  }

  ArmGeometry<N> geo_{};
  Params p_{};
  RegressorExtras extras_{};
};

}  // namespace hosmo
