/// @file
/// Physically consistent identification of a spatial arm (`identify
/// --physical`).  Each link's ten standard parameters (m, m·c, the inertia
/// about the link frame) are a function of ten free numbers by the
/// log-Cholesky parametrisation of its pseudo-inertia (Rucker and Wensing,
/// "Smooth parameterization of rigid-body inertia", IEEE RA-L 2022):
///
///   J = [ Σ  h ; hᵀ  m ] = U Uᵀ,   Σ = ½ tr(I)·1 − I,  h = m c,
///   U = e^α [ e^d1 s12 s13 t1 ; 0 e^d2 s23 t2 ; 0 0 e^d3 t3 ; 0 0 0 1 ],
///
/// so every value of the ten numbers is a rigid body with positive mass
/// and a pseudo-inertia that is positive definite (density realisable), and
/// every such body has one value.  The fit minimises the ML data cost on the
/// base parameters β = P π(θ) plus the robot file's nominal prior on π, by
/// Ceres; viscous friction, Coulomb friction and armature are held ≥ 0 by
/// bounds, offsets are free.  In π the problem is a convex quadratic over a
/// convex cone (J ≻ 0), and the parametrisation is a diffeomorphism onto
/// it, so a local minimum Ceres finds is the global one.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hosmo/core/base_parameters.hpp"
#include "hosmo/ident/estimate.hpp"

namespace hosmo {

/// A link's ten standard parameters, in the order of a spatial θ
/// (Ixx Ixy Ixz Iyy Iyz Izz, m·cx m·cy m·cz, m), from its log-Cholesky
/// numbers (α, d1, d2, d3, s12, s23, s13, t1, t2, t3).  T: double or a Jet.
template <typename T>
void standard_from_log_cholesky(const T* x, T* pi) {
  using std::exp;
  const T e = exp(x[0]);
  // U / e^α
  const T u11 = exp(x[1]), u22 = exp(x[2]), u33 = exp(x[3]);
  const T u12 = x[4], u23 = x[5], u13 = x[6];
  const T t1 = x[7], t2 = x[8], t3 = x[9];
  const T s = e * e;
  // J = U Uᵀ, U upper triangular: J_ij = Σ_k≥max(i,j) U_ik U_jk.
  const T S11 = s * (u11 * u11 + u12 * u12 + u13 * u13 + t1 * t1);
  const T S12 = s * (u12 * u22 + u13 * u23 + t1 * t2);
  const T S13 = s * (u13 * u33 + t1 * t3);
  const T S22 = s * (u22 * u22 + u23 * u23 + t2 * t2);
  const T S23 = s * (u23 * u33 + t2 * t3);
  const T S33 = s * (u33 * u33 + t3 * t3);
  const T tr = S11 + S22 + S33;
  pi[0] = tr - S11;  // Ixx = Σ22 + Σ33
  pi[1] = -S12;
  pi[2] = -S13;
  pi[3] = tr - S22;
  pi[4] = -S23;
  pi[5] = tr - S33;
  pi[6] = s * t1;  // h = J(0:3, 3) = e^2α t
  pi[7] = s * t2;
  pi[8] = s * t3;
  pi[9] = s;  // m = J44
}

/// The 4×4 pseudo-inertia of a link's ten standard parameters.
Eigen::Matrix4d pseudo_inertia(const double* pi);

/// The log-Cholesky numbers of a link whose pseudo-inertia is positive
/// definite; false (x untouched) if it is not.
bool log_cholesky_from_standard(const double* pi, double* x);

/// The smallest eigenvalue of each link's pseudo-inertia (> 0: physically
/// consistent) for a standard vector of `links` links.
Eigen::VectorXd link_feasibility(const Eigen::VectorXd& standard, int links);

struct PhysicalOptions {
  /// The prior on the standard parameters (the robot file's nominal values
  /// and variances, already divided by the prior weight).  Variance 0: no
  /// prior on that parameter.
  Eigen::VectorXd prior_mean, prior_variance;
  int max_iterations = 500;  ///< per start (two starts)
};

struct PhysicalFit {
  Eigen::VectorXd standard;             ///< π*: every link physically consistent
  Eigen::VectorXd beta;                 ///< P π*
  Eigen::VectorXd link_min_eigenvalue;  ///< of each link's pseudo-inertia at π*
  /// Links at the edge of the cone at π* (smallest pseudo-inertia eigenvalue
  /// ≤ 1e-9 of its largest, 1-based): degenerate bodies (mass on a plane, a
  /// line or a point) where the data push the fit against the constraint.
  std::vector<int> edge_links;
  /// The standard set nearest the prior (in its metric) that reduces to the
  /// unconstrained β̂, and its links' smallest pseudo-inertia eigenvalues.
  Eigen::VectorXd unconstrained_standard;
  Eigen::VectorXd unconstrained_link_min_eigenvalue;
  std::vector<int> infeasible_links;  ///< of that set (1-based link numbers)
  /// The whitened data cost Σ (r/σ)² of the unconstrained β̂ and of β*.
  double unconstrained_data_cost = 0, data_cost = 0;
  int iterations = 0;      ///< of both starts
  bool converged = false;  ///< false: the kept start stopped at max_iterations
  std::string report;      ///< Ceres' brief report
};

/// The physically consistent fit of a spatial arm with `links` links.
/// `reg`: the base regression; `base`: its base set (P); `noise_variance`:
/// per joint (the ML estimate's); `beta_unconstrained`: the unconstrained
/// estimate; `extras`: the columns after the links' (viscous always).
PhysicalFit physical_fit(const Regression& reg, const BaseParameters& base,
                         const Eigen::VectorXd& noise_variance,
                         const Eigen::VectorXd& beta_unconstrained, const RegressorExtras& extras,
                         int links, const PhysicalOptions& options);

}  // namespace hosmo
