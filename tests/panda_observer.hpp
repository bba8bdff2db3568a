/// @file
/// The 7-joint observer config the spatial runtime tests and benchmarks
/// share: the bundled Panda robot file's nominal base parameters, gains of
/// the order the export rule gives it, and sample values for each decision
/// kind.  Header-only (tests/ is on the include path of both).
#pragma once

#include <Eigen/Core>
#include <string>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/io/robot.hpp"

namespace hosmo::test {

/// The bundled Panda as it is deployed (HOSMO_SOURCE_DIR: the source tree).
inline ObserverConfig panda_config(ObserverKind kind) {
  ObserverConfig c;
  c.robot = load_robot(std::string(HOSMO_SOURCE_DIR) + "/configs/robots/franka_panda.yaml");
  c.kind = kind;
  c.sample_time = c.robot.sample_time;
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(7);
  c.lambda = 25 * one;
  c.alpha = 400 * one;
  c.gain = 2000 * one;
  c.alpha_star = 0.5 * one;
  c.beta = 20 * one;
  c.differentiator_bound = 50 * one;
  c.momentum_gain = 50 * one;
  c.p = 0.02 * one;
  c.a = 0.15 * one;
  c.threshold = one;
  return c;
}

/// c's decision set to `kind`, with valid sample values in every field (the
/// covariance a small multiple of the identity over c's parameters).
inline void set_sample_decision(ObserverConfig& c, DecisionKind kind) {
  const long n = c.robot.joints, P = c.robot.parameters.size();
  DecisionConfig& d = c.decision;
  d.kind = kind;
  d.t0 = d.c = d.kv = d.drift = Eigen::VectorXd::Constant(n, 0.5);
  d.ka = Eigen::VectorXd::Constant(n, 0.01);
  d.noise_variance = Eigen::VectorXd::Constant(n, 0.1);
  d.limit = Eigen::VectorXd::Constant(n, 3.0);
  d.covariance = 1e-4 * Eigen::MatrixXd::Identity(P, P);
}

}  // namespace hosmo::test
