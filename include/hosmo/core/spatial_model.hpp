/// @file
/// The spatial chain as a model of a robot description: the kinematics a
/// robot file gives (SpatialDescription), the model on the base parameters
/// (ReducedModel), and its ModelFactory.
///
/// θ of a spatial robot is always its base-parameter vector β (hosmo/core/
/// base_parameters.hpp) for the extras in use: the standard set has ten
/// parameters per link, of which many cannot be told apart by any motion.
/// A model built from β embeds it into a standard set with every dependent
/// parameter zero, which has the same torques, B(q) and n(q, q̇).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "hosmo/core/base_parameters.hpp"
#include "hosmo/core/model_interface.hpp"
#include "hosmo/core/robot.hpp"
#include "hosmo/core/spatial_chain.hpp"

namespace hosmo {

/// Kinematics and nominal inertial parameters of a spatial arm, as loaded
/// from a robot file (a DH table or a URDF), in the general joint form.
struct SpatialDescription {
  std::string kinematics;                    ///< "modified_dh", "classic_dh" or "urdf"
  std::string urdf;                          ///< the URDF file it came from (if any)
  std::vector<ChainJoint> joints;            ///< n
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< in the base frame (m/s²)
  Eigen::Matrix3d tip_R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d tip_p = Eigen::Vector3d::Zero();
  /// Nominal standard parameters with every extra, in the order of
  /// spatial_parameter_names(n, {coulomb, armature, offset}), and their variances.
  Eigen::VectorXd standard, standard_variance;
  Eigen::VectorXd position_min, position_max;  ///< joint limits (rad or m); ±inf if not given
  Eigen::VectorXd velocity_limits;             ///< |q̇| (rad/s or m/s); inf if not given
};

/// Every extra on: the layout of SpatialDescription::standard.
inline constexpr RegressorExtras kAllExtras{true, true, true};

/// The standard parameters of `standard` (all extras) kept for `extras`.
Eigen::VectorXd select_standard(int n, const Eigen::VectorXd& standard,
                                const RegressorExtras& extras);

/// The chain's geometry from a description (Precondition: joints.size() == N).
template <int N>
ChainGeometry<N> chain_geometry(const SpatialDescription& s, double coulomb_velocity) {
  ChainGeometry<N> g;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) g.joints[i] = s.joints[i];
  g.gravity = s.gravity;
  g.coulomb_velocity = coulomb_velocity;
  g.tip_R = s.tip_R;
  g.tip_p = s.tip_p;
  return g;
}

/// The base parameters of a spatial robot for `extras`: Gautier's QR over
/// 400 seeded random states (q in ±π, |q̇| ≤ 2, |q̈| ≤ 5), rank tolerance 1e-8
/// relative to the largest |R_ii| of the unit-column regressor.  Deterministic.
std::shared_ptr<const BaseParameters> spatial_base(const SpatialDescription& s,
                                                   const RegressorExtras& extras,
                                                   double coulomb_velocity);

/// The base set of a spatial robot for `extras` whose names are `names`
/// (say, read from a file that another build wrote), when those are a base
/// set of the same regressor: spatial_base may pivot onto other columns
/// where norms tie to rounding, and any independent set that spans the
/// regressor is equally valid.  Throws InputError (the reason) when not.
std::shared_ptr<const BaseParameters> spatial_base_named(const SpatialDescription& s,
                                                         const RegressorExtras& extras,
                                                         double coulomb_velocity,
                                                         const std::vector<std::string>& names);

/// The base set θ of a spatial robot is expressed in for `extras`: the
/// robot's own when it was found for them, else spatial_base.
std::shared_ptr<const BaseParameters> base_for(const RobotDescription& r,
                                               const RegressorExtras& extras);

/// Sets a spatial robot's θ to its nominal base parameters for its extras:
/// base, parameter_names, parameters = P π_nom, variances = diag(P Σ Pᵀ).
void set_nominal_base_parameters(RobotDescription& robot);

/// Any model of the interface on its base parameters: the regressor keeps
/// the independent columns, θ is β; everything else is the full model's.
template <ArmModel M>
class ReducedModel {
 public:
  using Full = M;
  using scalar_type = typename M::scalar_type;
  using Vec = typename M::Vec;
  using Mat = typename M::Mat;
  using Regressor = typename M::Regressor;
  static constexpr int kJoints = M::kJoints;

  ReducedModel() = default;
  /// Precondition: `base` is the base set of `model`'s standard parameters.
  ReducedModel(M model, std::shared_ptr<const BaseParameters> base)
      : model_(std::move(model)), base_(std::move(base)) {
    for (int i = 0; i < base_->rank; ++i)
      column_[static_cast<std::size_t>(i)] = base_->independent[static_cast<std::size_t>(i)];
  }

  [[nodiscard]] const M& full() const noexcept { return model_; }
  [[nodiscard]] const BaseParameters& base() const noexcept { return *base_; }
  [[nodiscard]] int parameter_count() const noexcept { return base_->rank; }
  [[nodiscard]] std::vector<std::string> parameter_names() const { return base_->names; }

  [[nodiscard]] Mat inertia(const Vec& q) const noexcept { return model_.inertia(q); }
  [[nodiscard]] Vec bias(const Vec& q, const Vec& dq) const noexcept { return model_.bias(q, dq); }
  [[nodiscard]] Vec inverse_dynamics(const Vec& q, const Vec& dq, const Vec& ddq) const noexcept {
    return model_.inverse_dynamics(q, dq, ddq);
  }
  [[nodiscard]] Vec forward_dynamics(const Vec& q, const Vec& dq, const Vec& tau) const noexcept {
    return model_.forward_dynamics(q, dq, tau);
  }
  void inertia_and_bias(const Vec& q, const Vec& dq, Mat& B, Vec& n) const noexcept {
    model_.inertia_and_bias(q, dq, B, n);
  }
  void inertia_bias_and_rate(const Vec& q, const Vec& dq, Mat& B, Vec& n,
                             Mat& Bdot) const noexcept {
    model_.inertia_bias_and_rate(q, dq, B, n, Bdot);
  }
  /// n, B q̇ and Ḃ q̇ in one pass, when the full model has that form.
  void momentum_terms(const Vec& q, const Vec& dq, Vec& n, Vec& p,
                      Vec& Bdot_dq) const noexcept requires
      requires(const M& m, const Vec& a, Vec& b) {
    m.momentum_terms(a, a, b, b, b);
  }
  { model_.momentum_terms(q, dq, n, p, Bdot_dq); }
  /// The full model's cos and sin of the joints, and bias from them
  /// (SpatialChain::bias_with_trig), when it has that form.
  void joint_trig(const Vec& q, Vec& c, Vec& s) const noexcept requires
      requires(const M& m, const Vec& a, Vec& b) {
    m.joint_trig(a, b, b);
  }
  { model_.joint_trig(q, c, s); }
  void bias_with_trig(const Vec& q, const Vec& c, const Vec& s, const Vec& dq,
                      Vec& n) const noexcept requires requires(const M& m, const Vec& a, Vec& b) {
    m.bias_with_trig(a, a, a, a, b);
  }
  { model_.bias_with_trig(q, c, s, dq, n); }
  /// Φ₁: the independent columns of the full regressor, in β's order.
  void regressor(const Vec& q, const Vec& dq, const Vec& ddq, Regressor& Phi) const noexcept {
    Regressor full;
    model_.regressor(q, dq, ddq, full);
    const int r = base_->rank;
    Phi.resize(kJoints, r);
    for (int k = 0; k < r; ++k) Phi.col(k) = full.col(column_[static_cast<std::size_t>(k)]);
  }

 private:
  M model_{};
  std::shared_ptr<const BaseParameters> base_;
  std::array<int, 14 * kJoints> column_{};
};

template <class T, int N>
using SpatialModel = ReducedModel<SpatialChain<T, N>>;

/// The spatial model of a robot description with θ = β.
template <class T, int N>
struct ModelFactory<ReducedModel<SpatialChain<T, N>>> {
  using Model = ReducedModel<SpatialChain<T, N>>;
  static Model make(const RobotDescription& r) { return make(r, r.parameters, r.extras); }
  /// θ empty: zero parameters (only the regressor is used).  θ's size must
  /// be the number of base parameters for `extras`.
  static Model make(const RobotDescription& r, const Eigen::VectorXd& theta,
                    const RegressorExtras& extras) {
    if (!r.spatial) throw std::invalid_argument("model: the robot has no spatial kinematics");
    std::shared_ptr<const BaseParameters> base = base_for(r, extras);
    if (theta.size() != 0 && theta.size() != base->rank)
      throw std::invalid_argument("model: θ has " + std::to_string(theta.size()) +
                                  " entries, the base set for its extras has " +
                                  std::to_string(base->rank));
    const Eigen::VectorXd standard =
        theta.size() ? base->embed(theta)
                     : Eigen::VectorXd::Zero(spatial_parameter_count(N, extras)).eval();
    const auto p = ChainParameters<double, N>::from_theta(standard, extras);
    const ChainGeometry<N> g = chain_geometry<N>(*r.spatial, r.coulomb_velocity);
    if constexpr (std::is_same_v<T, double>)
      return Model(SpatialChain<T, N>(g, p, extras), std::move(base));
    else
      return Model(SpatialChain<T, N>(g, p.template cast<T>(), extras), std::move(base));
  }
};

extern template class ReducedModel<SpatialChain<double, 2>>;
extern template class ReducedModel<SpatialChain<double, 3>>;
extern template class ReducedModel<SpatialChain<double, 4>>;
extern template class ReducedModel<SpatialChain<double, 5>>;
extern template class ReducedModel<SpatialChain<double, 6>>;
extern template class ReducedModel<SpatialChain<double, 7>>;

static_assert(RuntimeModel<ReducedModel<SpatialChain<double, 7>>>,
              "the spatial model is a runtime model");

}  // namespace hosmo
