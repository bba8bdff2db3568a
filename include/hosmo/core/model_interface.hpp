/// @file
/// The model interface the stages share (C++20 concepts).  The observers,
/// the Diagnoser and the export rule are templates on a model of
/// RuntimeModel; PlanarArm<double, N> is one model, and a second robot
/// family (a spatial chain) is a second model, not a second copy of the
/// observers.  Run-time dispatch on the joint count stays in one place
/// (dispatch_joints, hosmo/core/dispatch.hpp).
#pragma once

#include <concepts>
#include <string>
#include <vector>

namespace hosmo {

/// Any fully actuated arm with a parameter-linear model τ = Φ(q, q̇, q̈) θ:
/// - `inertia(q)`: B(q), symmetric positive definite;
/// - `bias(q, q̇)`: n = C(q, q̇) q̇ + g(q) + friction(q̇) (+ offset);
/// - `inverse_dynamics(q, q̇, q̈)` = B q̈ + n, `forward_dynamics(q, q̇, τ)`
///   = B⁻¹(τ − n);
/// - `regressor(q, q̇, q̈, Φ)`: Φ with Φ θ = inverse dynamics;
/// - `parameter_count()` and `parameter_names()`: θ's size and names in order.
/// `kJoints` is the compile-time joint count; `scalar_type` may be an
/// autodiff type (ceres::Jet) for identification.
template <class M>
concept ArmModel = requires(const M& m, const typename M::Vec& v, typename M::Regressor& phi) {
  typename M::scalar_type;
  typename M::Vec;
  typename M::Mat;
  typename M::Regressor;
  { M::kJoints } -> std::convertible_to<int>;
  { m.inertia(v) } -> std::convertible_to<typename M::Mat>;
  { m.bias(v, v) } -> std::convertible_to<typename M::Vec>;
  { m.inverse_dynamics(v, v, v) } -> std::convertible_to<typename M::Vec>;
  { m.forward_dynamics(v, v, v) } -> std::convertible_to<typename M::Vec>;
  m.regressor(v, v, v, phi);
  { m.parameter_count() } -> std::convertible_to<int>;
  { m.parameter_names() } -> std::convertible_to<std::vector<std::string>>;
};

/// What the 1 kHz runtime needs on top: double precision and the fused,
/// allocation-free, noexcept forms the observer steps call (one pass over
/// the kinematics for B and n, and for B, n and Ḃ).
template <class M>
concept RuntimeModel = ArmModel<M> && std::same_as<typename M::scalar_type, double> &&
    requires(const M& m, const typename M::Vec& v, typename M::Mat& B, typename M::Vec& n,
             typename M::Mat& Bdot) {
  { m.inertia_and_bias(v, v, B, n) }
  noexcept;
  { m.inertia_bias_and_rate(v, v, B, n, Bdot) }
  noexcept;
};

/// How a model is built from a robot description with identified
/// parameters (an `observer.yaml`'s model section): a specialisation per
/// model family with `static M make(const RobotDescription&)`.  PlanarArm's
/// is in hosmo/core/robot.hpp.
template <class M>
struct ModelFactory;

}  // namespace hosmo
