/// @file
/// A minimal 1 kHz control loop that embeds the hosmo runtime.
///
/// Start-up (may allocate, may throw): load observer.yaml once and build the
/// fixed-size Diagnoser.  Each cycle (allocation-free, noexcept): hand it the
/// measured joint positions and the commanded torques, read back the fault
/// estimate Δτ̂ (eq. 20) and the alarms (eq. 19).
///
/// The "robot" here is a recorded log (t, q, tau columns) replayed at 1 kHz:
/// replace read_sensors() and the torque command with your robot's I/O.
/// A controller is built for its arm's joint count: this one has two
/// builds, the 3-joint planar COMAU arm and a 7-joint spatial arm (a Franka
/// Panda), and takes the config that matches one of them.
///
///   control_loop OBSERVER.yaml LOG.csv [--realtime]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/core/spatial_model.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/observer.hpp"

namespace {

/// The loop for one compiled arm: Model is PlanarArm<double, 3> or
/// SpatialModel<double, 7>.
template <class Model>
int run(const hosmo::ObserverConfig& config, const hosmo::JointLog& robot, bool realtime) {
  constexpr int N = Model::kJoints;
  using Vec = Eigen::Matrix<double, N, 1>;
  hosmo::DiagnoserFor<Model> diagnoser(config);
  diagnoser.reset(Vec(robot.q.col(0)));

  // --- the 1 kHz loop ---------------------------------------------------------
  // The observer starts from rest: its first second is a transient whose
  // alarms mean nothing (`hosmo evaluate` does not score it either).
  constexpr double warmup_s = hosmo::kStartupTransient;
  const auto period = std::chrono::duration<double>(config.sample_time);
  auto next = std::chrono::steady_clock::now();
  Eigen::Matrix<bool, N, 1> was = Eigen::Matrix<bool, N, 1>::Constant(false);
  // The slowest step, and the slowest cycle after lost packets: that cycle
  // also steps the periods without a sample (bridge), and it has the same
  // period to do it in.
  double worst_us = 0, worst_gap_us = 0;
  int worst_gap_periods = 0;
  long onsets = 0, steps = 0;
  Vec q_last = robot.q.col(0), tau_last = robot.tau.col(0);
  for (long k = 0; k < robot.samples(); ++k) {
    const Vec q = robot.q.col(k);      // read_sensors()
    const Vec tau = robot.tau.col(k);  // the torque the controller commands this cycle
    // Lost packets (libfranka): the callback gets the next robot state with
    // the time since the last one, so `periods` > 1 arrives together with
    // this sample's q.  The periods without a sample are stepped as
    // `hosmo observe` and tune's replays step them, on q and τ interpolated
    // towards this sample (Diagnoser::bridge), so the loop raises the alarms
    // that observe raises on the same log, and a config behaves here as it
    // did in tuning.  (Stepping them on q extrapolated from the last two
    // samples instead gave configs with debounce 1 dozens of false onsets
    // on the Panda's fault run: docs/spatial.md §7.)
    const int periods =
        robot.steps.empty() || k == 0 ? 1 : robot.steps[static_cast<std::size_t>(k)];
    using clock = std::chrono::steady_clock;
    const clock::time_point c0 = periods > 1 ? clock::now() : clock::time_point();
    diagnoser.bridge(q_last, tau_last, q, tau, periods);
    steps += periods - 1;
    const clock::time_point t0 = clock::now();
    const hosmo::ObserverStatus st = diagnoser.step(q, tau);
    const clock::time_point t1 = clock::now();
    ++steps;
    const auto us = [](clock::duration d) {
      return std::chrono::duration<double, std::micro>(d).count();
    };
    worst_us = std::max(worst_us, us(t1 - t0));
    if (periods > 1 && us(t1 - c0) > worst_gap_us)
      worst_gap_us = us(t1 - c0), worst_gap_periods = periods;
    if (st == hosmo::ObserverStatus::diverged) diagnoser.reset(q);  // as `hosmo observe` does
    q_last = q, tau_last = tau;
    const auto& alarm = diagnoser.alarms();
    for (int i = 0; i < N; ++i) {
      if (alarm(i) && !was(i) && robot.t(k) - robot.t(0) >= warmup_s) {
        ++onsets;
        std::printf("t = %.3f s: alarm on joint %d, fault estimate %.2f N·m\n", robot.t(k), i + 1,
                    diagnoser.fault_estimate()(i));
      }
      was(i) = alarm(i);
    }
    if (realtime) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * periods);
      std::this_thread::sleep_until(next);
    }
  }
  char gap[96] = "";
  if (worst_gap_periods > 1)
    std::snprintf(gap, sizeof gap, ", slowest cycle after lost packets %.1f µs (%d periods)",
                  worst_gap_us, worst_gap_periods);
  std::printf(
      "control_loop: %d joints, %ld cycles (%ld samples), %ld alarm onsets after the %g s "
      "start-up transient, slowest step %.1f µs%s\n",
      N, steps, robot.samples(), onsets, warmup_s, worst_us, gap);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: control_loop OBSERVER.yaml LOG.csv [--realtime]\n");
    return 2;
  }
  const bool realtime = argc > 3 && std::string(argv[3]) == "--realtime";

  // --- start-up: the only place that reads files or allocates -------------
  hosmo::ObserverConfig config;
  hosmo::JointLog robot;
  try {
    config = hosmo::load_observer(argv[1]);
    const long n = config.robot.joints;
    const bool spatial = config.robot.is_spatial();
    if (!(n == 3 && !spatial) && !(n == 7 && spatial)) {
      std::fprintf(stderr,
                   "%s: a %ld-joint %s config; this controller is built for the 3-joint planar "
                   "arm and for a 7-joint spatial arm\n",
                   argv[1], n, spatial ? "spatial" : "planar");
      return 2;
    }
    robot = hosmo::read_log(argv[2], config.robot, 2, /*motion_only=*/true);
    hosmo::check_sample_times(robot, config.robot, config.sample_time);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "control_loop: %s\n", e.what());
    return 2;
  }
  if (config.robot.is_spatial())
    return run<hosmo::SpatialModel<double, 7>>(config, robot, realtime);
  return run<hosmo::PlanarArm<double, 3>>(config, robot, realtime);
}
