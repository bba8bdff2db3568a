/// @file
/// Joint-space logs (`hosmo-log/1`): from a CSV table to validated arrays, and
/// from a simulation to a CSV table.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hosmo/core/robot.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/sim/simulator.hpp"

namespace hosmo {

/// A log in this project's convention (SI units, q = 0 along +x).
struct JointLog {
  std::string source;
  Eigen::VectorXd t;      ///< s, strictly increasing
  Eigen::MatrixXd q;      ///< n × samples (rad)
  Eigen::MatrixXd tau;    ///< commanded torque (N·m)
  Eigen::MatrixXd dq;     ///< empty when the log has none
  Eigen::MatrixXd ddq;    ///< empty when the log has none
  Eigen::MatrixXd fault;  ///< true Δτ, empty when the log has none
  [[nodiscard]] long samples() const { return t.size(); }
};

/// Extracts q, τ (and dq, ddq, fault when present) for `robot` through its
/// column map, applying scale, sign and offset.  Errors name the file, line
/// (row 1 is the header's line) and column: a missing column, a non-finite
/// value, time not strictly increasing, fewer than `min_samples` rows.
JointLog to_joint_log(const CsvTable& table, const RobotDescription& robot, long min_samples = 2);

/// Reads a CSV log for `robot` (read_csv + to_joint_log).  With
/// `motion_only`, only t, q and τ are parsed (dq, ddq, fault are skipped).
JointLog read_log(const std::string& path, const RobotDescription& robot, long min_samples = 2,
                  bool motion_only = false);

/// The metadata lines a simulated log starts with (format, scenario, seed, ...).
std::vector<std::string> simulation_comments(const Scenario& scenario);

/// A `hosmo-log/1` table of a simulation: t, q, tau, [dq], [ddq], fault.
CsvTable simulation_table(const SimulationResult& result, const LogSpec& spec,
                          const std::vector<std::string>& comments);

}  // namespace hosmo
