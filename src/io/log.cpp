/// @file
/// Joint-space log extraction and simulation output tables.
#include "hosmo/io/log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hosmo/core/error.hpp"
#include "hosmo/core/number.hpp"

namespace hosmo {

namespace {

long header_line(const CsvTable& t) { return static_cast<long>(t.comments.size()) + 1; }

Eigen::MatrixXd columns(const CsvTable& table, const std::vector<std::string>& names,
                        double scale) {
  Eigen::MatrixXd m(static_cast<long>(names.size()), static_cast<long>(table.rows()));
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& col = table.values[static_cast<std::size_t>(table.require(names[i]))];
    for (std::size_t r = 0; r < col.size(); ++r) {
      if (!std::isfinite(col[r]))
        throw InputError::at(table.source, header_line(table) + 1 + static_cast<long>(r), names[i],
                             "value is not finite (NaN or inf)");
      m(static_cast<long>(i), static_cast<long>(r)) = col[r] * scale;
    }
  }
  return m;
}

bool all_present(const CsvTable& t, const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (t.find(n) < 0) return false;
  return !names.empty();
}

std::vector<std::string> numbered(const std::string& prefix, int n) {
  std::vector<std::string> v;
  for (int i = 1; i <= n; ++i) v.push_back(prefix + std::to_string(i));
  return v;
}

}  // namespace

namespace {
std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace

long first_data_line(const CsvTable& table) { return header_line(table) + 1; }

namespace {

/// The range rules of one sample (docs/formats.md).
void check_sample(const RobotDescription& robot, const std::string& source, long line,
                  const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& tau) {
  const ColumnMap& cm = robot.columns;
  for (long i = 0; i < q.size(); ++i)
    if (std::abs(q(i)) > 1e4)
      throw InputError::at(source, line, cm.q[static_cast<std::size_t>(i)],
                           "|q| = " + g(std::abs(q(i))) +
                               " rad is beyond 1e4 rad: not a joint angle (check the column "
                               "and its unit scale)");
  if (robot.torque_limits.size() != tau.size()) return;
  for (long i = 0; i < tau.size(); ++i)
    if (std::isfinite(robot.torque_limits(i)) && std::abs(tau(i)) > 100.0 * robot.torque_limits(i))
      throw InputError::at(source, line, cm.tau[static_cast<std::size_t>(i)],
                           "|tau| = " + g(std::abs(tau(i))) +
                               " N·m is over 100 × the joint's torque limit (" +
                               g(robot.torque_limits(i)) +
                               " N·m in the robot file): check the column and its unit scale");
}

/// The sample-time rule of one step.
void check_step(double dt, double sample_time, const std::string& source, long line,
                const std::string& column, double tolerance) {
  if (std::abs(dt - sample_time) > tolerance * sample_time)
    throw InputError::at(
        source, line, column,
        "time step " + g(dt * 1e3) + " ms differs from the config's sample_time " +
            g(sample_time * 1e3) + " ms by more than " + g(tolerance * 100) +
            " %: resample the log to the controller's rate, or export/tune a config for this "
            "rate");
}

}  // namespace

void check_log_ranges(const JointLog& log, const RobotDescription& robot, long first_line) {
  for (long k = 0; k < log.q.cols(); ++k)
    check_sample(robot, log.source, first_line + k, log.q.col(k), log.tau.col(k));
}

void check_time_step(const Eigen::VectorXd& t, double sample_time, const std::string& source,
                     long first_line, double tolerance) {
  for (long k = 1; k < t.size(); ++k)
    check_step(t(k) - t(k - 1), sample_time, source, first_line + k, "t", tolerance);
}

int StampGrid::advance(double t, const std::string& source, long line, const std::string& column) {
  auto ms = [](double s) { return g(s * 1e3) + " ms"; };
  if (count_ == 0) {  // the first stamp: the grid's origin
    t0_ = prev_t_ = t;
    count_ = 1;
    return 0;
  }
  // The grid is a line t = t0 + mean_y + b (slot − mean_u) fitted to the
  // stamps against their periods by least squares that forget (over all
  // stamps at first, then over about the last kMemory), so that it follows a
  // recorder whose clock runs at another rate than the controller's (a PC
  // clock 50 ppm fast drifts one period in 20 s). Its slope b is the nominal
  // period until kSlopeStart stamps are in.
  const double y = t - t0_;
  const double b = count_ >= kSlopeStart && cuu_ > 0 ? cuy_ / cuu_ : h_;
  const double x = mean_u_ + (y - mean_y_) / b;  // the stamp's place on the grid, in periods
  const long slot = std::lround(x);
  const double off = x - static_cast<double>(slot);
  if (std::abs(off) > 0.45)
    throw InputError::at(
        source, line, column,
        "stamp " + format_number(t) + " s is " + ms(std::abs(off) * h_) + " off the " + ms(h_) +
            " grid of the earlier samples (jittered stamps may be off by up to 0.45 periods)");
  const long step = slot - last_;
  if (step < 1)
    throw InputError::at(source, line, column,
                         "two samples in one " + ms(h_) + " period (" + format_number(prev_t_) +
                             " and " + format_number(t) +
                             " s): the log is faster than the config's sample_time");
  if (step > kMaxGap)
    throw InputError::at(source, line, column,
                         "a gap of " + ms(t - prev_t_) + " (" + std::to_string(step - 1) +
                             " lost samples, at most " + std::to_string(kMaxGap - 1) +
                             " are bridged): split the log there");
  // The fitted period against the controller's: the stamps' clock rate.
  const double rate = b / h_ - 1.0;
  if (count_ >= kMemory && std::abs(rate) > kMaxClockRate)
    throw InputError::at(
        source, line, column,
        "the stamps' period is " + g(rate * 1e6) + " ppm off the config's sample_time " + ms(h_) +
            " (at most " + g(kMaxClockRate * 1e6) +
            " ppm is followed): the log's clock or rate is not the config's; resample it, or "
            "export/tune a config for its rate");
  if (step > 1) {
    if (run_++ == 0) run_line_ = line;
    if (run_ >= 10)
      throw InputError::at(source, run_line_, column,
                           "time step " + ms(t - prev_t_) + " differs from the config's " +
                               "sample_time " + ms(h_) +
                               ": ten steps in a row skip a period, so the log is at another "
                               "rate; resample it, or export/tune a config for its rate");
  } else {
    run_ = 0;
  }
  // This stamp into the fit (exponentially weighted means and covariances).
  ++count_;
  const double w = 1.0 / static_cast<double>(std::min(count_, kMemory));
  const double du = static_cast<double>(slot) - mean_u_, dy = y - mean_y_;
  mean_u_ += w * du;
  mean_y_ += w * dy;
  cuu_ = (1.0 - w) * (cuu_ + w * du * du);
  cuy_ = (1.0 - w) * (cuy_ + w * du * dy);
  last_ = slot;
  prev_t_ = t;
  return static_cast<int>(step);
}

void check_sample_times(JointLog& log, const RobotDescription& robot, double sample_time) {
  log.steps.clear();
  if (!robot.jittered_stamps) {
    check_time_step(log.t, sample_time, log.source, log.first_line);
    return;
  }
  StampGrid grid(sample_time);
  std::vector<int> steps(static_cast<std::size_t>(log.samples()));
  bool gaps = false;
  for (long k = 0; k < log.samples(); ++k) {
    steps[static_cast<std::size_t>(k)] =
        grid.advance(log.t(k), log.source, log.first_line + k, robot.columns.t);
    gaps = gaps || steps[static_cast<std::size_t>(k)] > 1;
  }
  if (gaps) log.steps = std::move(steps);
}

namespace {

/// A log with joint columns past the robot's n (q{n+1} or tau{n+1}, under
/// the default names) is most likely one of another arm: a warning, since a
/// log may carry joints the model leaves out.
void warn_extra_joints(const std::vector<std::string>& header, const RobotDescription& robot,
                       const std::string& source) {
  const int n = robot.joints;
  const ColumnMap& cm = robot.columns;
  if (cm.q != numbered("q", n) || cm.tau != numbered("tau", n)) return;
  std::string extra;
  const std::string next = std::to_string(n + 1);
  for (const std::string& prefix : {std::string("q"), std::string("tau")}) {
    const std::string name = prefix + next;
    if (std::find(header.begin(), header.end(), name) == header.end()) continue;
    if (!extra.empty()) extra += ", ";
    extra += name;
  }
  if (extra.empty()) return;
  const std::string whose = !robot.source.empty() ? "the robot file " + robot.source
                            : !robot.name.empty() ? robot.name
                                                  : std::string("the robot");
  std::fprintf(stderr,
               "hosmo: warning: %s has joint columns past the %d joints of %s (%s): is it a log "
               "of another arm? Only q1..q%d and tau1..tau%d are read\n",
               source.c_str(), n, whose.c_str(), extra.c_str(), n, n);
}

}  // namespace

JointLog to_joint_log(const CsvTable& table, const RobotDescription& robot, long min_samples) {
  const ColumnMap& cm = robot.columns;
  const int n = robot.joints;
  JointLog log;
  log.source = table.source;
  log.first_line = first_data_line(table);
  const long rows = static_cast<long>(table.rows());
  // Check every required column first so the message lists the first one missing.
  (void)table.require(cm.t);
  for (const auto& c : cm.q) (void)table.require(c);
  for (const auto& c : cm.tau) (void)table.require(c);
  warn_extra_joints(table.header, robot, table.source);
  if (rows < min_samples)
    throw InputError::at(table.source, 0, "",
                         "has " + std::to_string(rows) + " samples, at least " +
                             std::to_string(min_samples) + " are needed");
  log.t = columns(table, {cm.t}, cm.time_scale).row(0).transpose();
  for (long r = 1; r < rows; ++r)
    if (!(log.t(r) > log.t(r - 1)))
      throw InputError::at(table.source, header_line(table) + 1 + r, cm.t,
                           "time is not strictly increasing (" + format_number(log.t(r)) +
                               " after " + format_number(log.t(r - 1)) + ")");
  log.q = columns(table, cm.q, cm.angle_scale);
  for (int i = 0; i < n; ++i)
    log.q.row(i) = (log.q.row(i).array() * robot.joint_sign(i) + robot.joint_offset(i)).matrix();
  log.tau = columns(table, cm.tau, cm.torque_scale);
  for (int i = 0; i < n; ++i) log.tau.row(i) *= robot.joint_sign(i);
  if (all_present(table, cm.dq)) {
    log.dq = columns(table, cm.dq, cm.angle_scale);
    for (int i = 0; i < n; ++i) log.dq.row(i) *= robot.joint_sign(i);
  }
  if (const auto names = numbered("ddq", n); all_present(table, names)) {
    log.ddq = columns(table, names, cm.angle_scale);
    for (int i = 0; i < n; ++i) log.ddq.row(i) *= robot.joint_sign(i);
  }
  if (const auto names = numbered("fault", n); all_present(table, names)) {
    log.fault = columns(table, names, cm.torque_scale);
    for (int i = 0; i < n; ++i) log.fault.row(i) *= robot.joint_sign(i);
  }
  check_log_ranges(log, robot, first_data_line(table));
  return log;
}

std::vector<std::string> log_columns(const RobotDescription& robot, bool motion_only) {
  const ColumnMap& cm = robot.columns;
  std::vector<std::string> keep = {cm.t};
  keep.insert(keep.end(), cm.q.begin(), cm.q.end());
  keep.insert(keep.end(), cm.tau.begin(), cm.tau.end());
  if (!motion_only) {
    keep.insert(keep.end(), cm.dq.begin(), cm.dq.end());
    for (const char* prefix : {"ddq", "fault"})
      for (const auto& n : numbered(prefix, robot.joints)) keep.push_back(n);
  }
  return keep;
}

JointLog read_log(const std::string& path, const RobotDescription& robot, long min_samples,
                  bool motion_only) {
  const auto keep = log_columns(robot, motion_only);
  return to_joint_log(read_csv(path, &keep), robot, min_samples);
}

JointLog parse_log(std::string_view text, const std::string& source, const RobotDescription& robot,
                   long min_samples, bool motion_only) {
  const auto keep = log_columns(robot, motion_only);
  return to_joint_log(parse_csv(text, source, &keep), robot, min_samples);
}

LogStream::LogStream(const RobotDescription& robot, double sample_time, std::string source,
                     Rules rules)
    : robot_(robot),
      sample_time_(sample_time),
      source_(std::move(source)),
      rules_(rules),
      grid_(sample_time > 0 ? sample_time : 1.0) {
  q_.resize(robot.joints);
  tau_.resize(robot.joints);
}

LogStream::Line LogStream::feed(std::string_view line, long line_no) {
  if (line_no == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
    line.remove_prefix(3);  // a UTF-8 byte-order mark, as in file mode
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const int n = robot_.joints;
  const ColumnMap& cm = robot_.columns;
  const bool file = rules_ == Rules::file;
  // A file's blank line is one of blanks (parse_csv's), a stream's an empty one.
  const bool blank =
      file ? line.find_first_not_of(" \t\r") == std::string_view::npos : line.empty();
  if (header_.empty()) {
    if (blank || line.front() == '#') return Line::skipped;
    std::vector<std::string> names = parse_csv_header(line, source_, line_no);
    auto col = [&](const std::string& name) {
      for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return i;
      if (file) throw_missing_column(source_, names, name);  // read_log's words
      throw InputError::at(source_, line_no, name,
                           "required column is missing from the stream header");
    };
    std::vector<long> slot(names.size(), -1);
    slot[col(cm.t)] = 0;
    for (int i = 0; i < n; ++i) slot[col(cm.q[static_cast<std::size_t>(i)])] = 1 + i;
    for (int i = 0; i < n; ++i) slot[col(cm.tau[static_cast<std::size_t>(i)])] = 1 + n + i;
    warn_extra_joints(names, robot_, source_);
    header_ = std::move(names);
    slot_ = std::move(slot);
    row_.assign(static_cast<std::size_t>(1 + 2 * n), 0.0);
    return Line::header;
  }
  if (blank) {
    if (file && blank_line_ == 0) blank_line_ = line_no;
    return Line::skipped;
  }
  if (blank_line_ > 0)  // Rules::file: blank lines are allowed at the end only
    throw InputError::at(source_, blank_line_, "", "empty line inside the data");
  const long bad = parse_csv_row(line, header_, slot_, row_.data(), source_, line_no,
                                 /*allow_nonfinite=*/!file);
  if (bad >= 0) {
    bad_field_ = header_[static_cast<std::size_t>(bad)];
    // A sample the caller skips is a lost period: the next one is bridged
    // over it (regular stamps; the jittered grid counts periods itself).
    if (started_) ++skipped_;
    return Line::non_finite;
  }
  const double t = row_[0] * cm.time_scale;
  for (int i = 0; i < n; ++i) {
    q_(i) = row_[static_cast<std::size_t>(1 + i)] * cm.angle_scale * robot_.joint_sign(i) +
            robot_.joint_offset(i);
    tau_(i) = row_[static_cast<std::size_t>(1 + n + i)] * cm.torque_scale * robot_.joint_sign(i);
  }
  check_sample(robot_, source_, line_no, q_, tau_);
  if (started_) {
    if (!(t > t_prev_))
      throw InputError::at(source_, line_no, cm.t,
                           "time is not strictly increasing (" + format_number(t) + " after " +
                               format_number(t_prev_) + ")");
    if (sample_time_ > 0 && !robot_.jittered_stamps) {
      if (skipped_ == 0) {
        check_step(t - t_prev_, sample_time_, source_, line_no, cm.t, 0.1);
      } else {
        // After skipped samples: the step spans them, each within 10 %.
        const int periods = skipped_ + 1;
        if (periods > StampGrid::kMaxGap)
          throw InputError::at(source_, line_no, cm.t,
                               std::to_string(skipped_) +
                                   " non-finite samples in a row were skipped (at most " +
                                   std::to_string(StampGrid::kMaxGap - 1) +
                                   " are bridged): the stream has lost its signal");
        if (std::abs(t - t_prev_ - periods * sample_time_) > 0.1 * sample_time_)
          throw InputError::at(source_, line_no, cm.t,
                               "time step " + g((t - t_prev_) * 1e3) + " ms over " +
                                   std::to_string(skipped_) + " skipped sample(s) is not " +
                                   std::to_string(periods) + " × the config's sample_time " +
                                   g(sample_time_ * 1e3) + " ms within 10 % of a period");
      }
    }
  }
  if (robot_.jittered_stamps && sample_time_ > 0)
    steps_ = grid_.advance(t, source_, line_no, cm.t);
  else
    steps_ = started_ ? 1 + skipped_ : 0;
  skipped_ = 0;
  started_ = true;
  t_prev_ = t;
  t_ = t;
  return Line::sample;
}

std::vector<std::string> simulation_comments(const Scenario& sc) {
  return {"format: hosmo-log/1", "scenario: " + sc.name, "seed: " + std::to_string(sc.seed),
          "sample_time: " + format_number(sc.robot.sample_time), "robot: " + sc.robot.name};
}

CsvTable simulation_table(const SimulationResult& r, const LogSpec& spec,
                          const std::vector<std::string>& comments, std::uint64_t seed) {
  CsvTable t;
  t.comments = comments;
  t.time_decimals = grid_decimals(r.sample_time);
  // The written samples and their stamps (every sample, at k·h, unless the
  // log emulates a real controller's stamps).
  const LoggedSamples logged = logged_samples(r, spec, seed);
  const std::vector<long>& rows = logged.rows;
  const std::vector<double>& stamps = logged.stamps;
  const long m = static_cast<long>(rows.size());
  auto row = [&](const Eigen::MatrixXd& M, long i) {
    std::vector<double> v(static_cast<std::size_t>(m));
    for (long k = 0; k < m; ++k)
      v[static_cast<std::size_t>(k)] = M(i, rows[static_cast<std::size_t>(k)]);
    return v;
  };
  t.add("t", stamps);
  auto block = [&](const char* prefix, const Eigen::MatrixXd& M) {
    for (int i = 0; i < r.joints; ++i) t.add(prefix + std::to_string(i + 1), row(M, i));
  };
  block("q", r.q);
  block("tau", r.tau);
  if (spec.velocities) block("dq", r.dq);
  if (spec.accelerations) block("ddq", r.ddq);
  block("fault", r.fault);
  return t;
}

}  // namespace hosmo
