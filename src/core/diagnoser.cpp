/// @file
/// Observer config validation.
#include "hosmo/core/diagnoser.hpp"

#include <cstdio>

#include "hosmo/core/dispatch.hpp"

namespace hosmo {

const char* observer_kind_name(ObserverKind k) noexcept {
  switch (k) {
    case ObserverKind::super_twisting:
      return "super_twisting";
    case ObserverKind::sub_optimal:
      return "sub_optimal";
    case ObserverKind::momentum:
      return "momentum";
  }
  return "?";
}

namespace {
std::string shortest(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

bool ObserverConfig::is_valid(std::string* error, std::string* field_out) const {
  const long n = robot.joints;
  auto fail = [&](const std::string& field, const std::string& rule) {
    if (error) *error = "field '" + field + "': " + rule;
    if (field_out) *field_out = field;
    return false;
  };
  auto per_joint = [&](const Eigen::VectorXd& v, const char* field, double lo, bool strict,
                       double hi = INFINITY) {
    if (v.size() != n) return fail(field, "needs " + std::to_string(n) + " values (one per joint)");
    for (long i = 0; i < n; ++i)
      if (!std::isfinite(v(i)) || (strict ? !(v(i) > lo) : !(v(i) >= lo)) || !(v(i) < hi))
        return fail(field, std::string("each value must be finite, ") + (strict ? "> " : ">= ") +
                               shortest(lo) + (std::isfinite(hi) ? " and < " + shortest(hi) : ""));
    return true;
  };
  const int most = robot.is_spatial() ? kMaxChainJoints : kMaxJoints;
  if (n < 2 || n > most)
    return fail("model.robot.joints",
                std::string("must be 2..") + std::to_string(most) +
                    (robot.is_spatial() ? " for a spatial arm" : " for a planar arm"));
  if (!(sample_time > 0)) return fail("observer.sample_time", "must be positive");
  switch (kind) {
    case ObserverKind::super_twisting:
      if (!per_joint(lambda, "observer.lambda", 0, true) ||
          !per_joint(alpha, "observer.alpha", 0, true))
        return false;
      break;
    case ObserverKind::sub_optimal:
      if (!per_joint(gain, "observer.gain", 0, true) ||
          !per_joint(alpha_star, "observer.alpha_star", 0, true, 1.0 + 1e-12) ||
          !per_joint(beta, "observer.beta", 0, true) ||
          !per_joint(differentiator_bound, "observer.differentiator_bound", 0, true))
        return false;
      break;
    case ObserverKind::momentum:
      if (!per_joint(momentum_gain, "observer.momentum_gain", 0, true)) return false;
      break;
  }
  if (!per_joint(p, "observer.filter.p", 0, false) ||
      !per_joint(a, "observer.filter.a", 0, false, 0.2) ||
      !per_joint(threshold, "observer.thresholds", 0, true))
    return false;
  if (debounce < 1) return fail("observer.debounce", "must be at least 1");
  if (hold < 0) return fail("observer.hold", "must be non-negative");
  if (!(divergence_bound > 0)) return fail("observer.divergence_bound", "must be positive");
  return true;
}

}  // namespace hosmo
