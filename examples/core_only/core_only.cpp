/// @file
/// The runtime with hosmo::core alone (Eigen only): an observer config built
/// in code (a controller that cannot read YAML would fill it from its own
/// storage), a 3-link arm held still by gravity compensation and PD, and a
/// −50 N·m actuator fault on joint 1 from t = 1 s.  Prints when the alarm of
/// eq. (19) rises and the fault estimate of eq. (20) a little later.
#include <cstdio>

#include "hosmo/core.hpp"

int main() {
  using Vec = Eigen::Vector3d;
  hosmo::ObserverConfig c;
  hosmo::RobotDescription& r = c.robot;
  r.name = "COMAU SMART3-S2 (planar), Table II";
  r.joints = 3;
  r.lengths = Vec(0.65, 0.6576, 0.34);
  r.torque_limits = Vec(1825, 528, 71);
  r.reducer_ratios = Vec(207, 60, 37);
  r.joint_offset = Vec::Zero();
  r.joint_sign = Vec::Ones();
  r.parameters.resize(9);
  r.parameters << 0.297, 10.07, 87.91, 57.03, 9.21, 0.316, 66.3, 14.71, 8.29;
  r.variances = Eigen::VectorXd::Zero(9);
  c.kind = hosmo::ObserverKind::super_twisting;
  c.sample_time = 0.001;
  c.lambda = Vec(3.8, 6.3, 10.05);
  c.alpha = Vec(7.05, 19.44, 49.39);
  c.p = Vec::Constant(0.02);
  c.a = Vec::Constant(0.15);
  c.threshold = Vec(25, 10, 3);
  std::string error;
  if (!c.is_valid(&error)) {
    std::fprintf(stderr, "core_only: invalid config: %s\n", error.c_str());
    return 2;
  }
  hosmo::Diagnoser<3> dg(c);
  const hosmo::PlanarArm<double, 3> plant(r.geometry<3>(), r.arm_parameters<3>());
  Vec q(0.3, -0.6, 0.5), dq = Vec::Zero();
  const Vec q_ref = q;
  dg.reset(q);
  double alarm_at = -1, estimate = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * c.sample_time;
    const Vec tau = plant.gravity(q) + 400.0 * (q_ref - q) - 40.0 * dq;
    const Vec fault(t >= 1.0 ? -50.0 : 0.0, 0.0, 0.0);
    (void)dg.step(q, tau);  // the observer sees the command, not the fault
    if (alarm_at < 0 && t >= 1.0 && dg.alarms()(0)) alarm_at = t;
    if (t < 1.0 && dg.alarms().any() && t > 0.5) {
      std::fprintf(stderr, "core_only: false alarm at t = %.3f s\n", t);
      return 1;
    }
    estimate = dg.fault_estimate()(0);
    // The plant: semi-implicit Euler at the control rate with the faulty torque.
    const Vec ddq = plant.forward_dynamics(q, dq, tau + fault);
    dq += c.sample_time * ddq;
    q += c.sample_time * dq;
  }
  if (alarm_at < 0) {
    std::fprintf(stderr, "core_only: the fault on joint 1 was not detected\n");
    return 1;
  }
  std::printf("core_only: fault on joint 1 detected %.0f ms after its onset; estimate %.1f N·m "
              "(true -50)\n",
              1000 * (alarm_at - 1.0), estimate);
  return 0;
}
