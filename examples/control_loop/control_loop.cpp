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
///
///   control_loop OBSERVER.yaml LOG.csv [--realtime]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/observer.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: control_loop OBSERVER.yaml LOG.csv [--realtime]\n");
    return 2;
  }
  const bool realtime = argc > 3 && std::string(argv[3]) == "--realtime";
  constexpr int N = 3;  // the joints this controller was built for
  using Vec = Eigen::Matrix<double, N, 1>;

  // --- start-up: the only place that reads files or allocates -------------
  hosmo::ObserverConfig config;
  hosmo::JointLog robot;
  try {
    config = hosmo::load_observer(argv[1]);
    if (config.robot.joints != N) {
      std::fprintf(stderr, "%s: a %ld-joint config, this controller has %d joints\n", argv[1],
                   static_cast<long>(config.robot.joints), N);
      return 2;
    }
    robot = hosmo::read_log(argv[2], config.robot, 2, /*motion_only=*/true);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "control_loop: %s\n", e.what());
    return 2;
  }
  hosmo::Diagnoser<N> diagnoser(config);
  diagnoser.reset(Vec(robot.q.col(0)));

  // --- the 1 kHz loop ---------------------------------------------------------
  // The observer starts from rest: its first second is a transient whose
  // alarms mean nothing (`hosmo evaluate` does not score it either).
  constexpr double warmup_s = hosmo::kStartupTransient;
  const auto period = std::chrono::duration<double>(config.sample_time);
  auto next = std::chrono::steady_clock::now();
  Eigen::Matrix<bool, N, 1> was = Eigen::Matrix<bool, N, 1>::Constant(false);
  double worst_us = 0;
  long onsets = 0;
  for (long k = 0; k < robot.samples(); ++k) {
    const Vec q = robot.q.col(k);      // read_sensors()
    const Vec tau = robot.tau.col(k);  // the torque the controller commands this cycle
    const auto t0 = std::chrono::steady_clock::now();
    const hosmo::ObserverStatus s = diagnoser.step(q, tau);
    const auto t1 = std::chrono::steady_clock::now();
    worst_us = std::max(worst_us, std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (s == hosmo::ObserverStatus::diverged) diagnoser.reset(q);  // as `hosmo observe` does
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
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  }
  std::printf(
      "control_loop: %ld cycles, %ld alarm onsets after the %g s start-up transient, slowest "
      "step %.1f µs\n",
      robot.samples(), onsets, warmup_s, worst_us);
  return 0;
}
