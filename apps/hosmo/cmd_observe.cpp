/// @file
/// `hosmo export`, `hosmo observe` and `hosmo evaluate`: the runtime stage.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <Eigen/LU>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "commands.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/diagnosis_file.hpp"
#include "hosmo/io/json.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/model.hpp"
#include "hosmo/io/observer.hpp"
#include "hosmo/io/output.hpp"

namespace hosmo::cli {

namespace {

/// The diagnosis file's comment lines and header row (docs/formats.md), the
/// same for a log file and a stream.
std::string diagnosis_head(int n, const std::string& config, const std::string& log) {
  std::string h = "# format: hosmo-diagnosis/1\n# config: " + config + "\n# log: " + log + "\nt";
  for (int i = 1; i <= n; ++i) h += ",alarm" + std::to_string(i);
  for (int i = 1; i <= n; ++i) h += ",fault_est" + std::to_string(i);
  h += '\n';
  return h;
}

/// One diagnosis row, the same bytes in file and stream mode: the stamp, n
/// alarms as 0 or 1, n fault estimates (finite: the caller checked them).
template <class Alarm>
void append_diagnosis_row(std::string& out, double t, int decimals, int n, const Alarm* alarm,
                          const double* estimate) {
  append_stamp(out, t, decimals);
  for (int i = 0; i < n; ++i) out += alarm[i] ? ",1" : ",0";
  for (int i = 0; i < n; ++i) {
    out += ',';
    append_number(out, estimate[i]);
  }
  out += '\n';
}

}  // namespace

std::string delay_ms(double seconds) {
  // One decimal of a millisecond: the resolution of a 1 kHz log is 1 ms, so
  // more digits would only print the floating-point noise of t.
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 1000.0 * seconds);
  return b;
}

JointLog read_truth_log(const std::string& path, int n) {
  // A hosmo-log/1 file: default column names.
  RobotDescription generic;
  generic.name = "the diagnosis";  // in a warning about the log's joints
  generic.joints = n;
  generic.joint_offset = Eigen::VectorXd::Zero(n);
  generic.joint_sign = Eigen::VectorXd::Ones(n);
  for (int i = 1; i <= n; ++i) {
    generic.columns.q.push_back("q" + std::to_string(i));
    generic.columns.tau.push_back("tau" + std::to_string(i));
    generic.columns.dq.push_back("dq" + std::to_string(i));
  }
  return read_log(path, generic, 2);
}

void warn_unless_diagnosed_log(const Diagnosis& d, const std::string& truth_path,
                               const char* verb) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (d.log.empty() || d.log == "-" || !fs::is_regular_file(d.log, ec)) return;
  if (fs::equivalent(d.log, truth_path, ec)) return;
  if (fs::file_size(d.log, ec) == fs::file_size(truth_path, ec) &&
      read_text(d.log) == read_text(truth_path))
    return;  // a copy
  std::fprintf(stderr,
               "%s: warning: the diagnosis was observed on %s (its '# log:' line), and --truth "
               "%s is another file: the scores are of another log\n",
               verb, d.log.c_str(), truth_path.c_str());
}

/// observe's summary on stderr, the same for a file and a stream: the rows,
/// the alarm onsets, and those of the start-up transient (`warmup` s).
void print_observe_summary(long rows, const std::vector<AlarmOnset>& onsets, double t0,
                           double warmup, const std::string& out) {
  std::string startup;
  long in_startup = 0;
  for (const AlarmOnset& a : onsets)
    if (a.startup) {
      ++in_startup;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%sjoint %d at %.3f s", startup.empty() ? "" : ", ",
                    a.joint + 1, a.t - t0);
      startup += buf;
    }
  std::fprintf(stderr, "observe: %ld samples, %zu alarm onsets -> %s\n", rows, onsets.size(),
               out == "-" ? "standard output" : out.c_str());
  if (in_startup > 0)
    std::fprintf(stderr,
                 "observe: %ld of them in the start-up transient (the first %g s, which "
                 "evaluate with the same --warmup does not score): %s\n",
                 in_startup, warmup, startup.c_str());
}

void check_no_fault_in_warmup(const Diagnosis& d, const Evaluation& ev,
                              const std::string& truth_path, double warmup) {
  // The warm-up leaves the start-up transient's alarms unscored as false
  // alarms; a fault starting within it would count them as its detection.
  for (const auto& e : ev.events)
    if (d.t.size() > 0 && e.onset >= d.t(0) &&
        e.onset - d.t(0) < warmup)  // (before: not diagnosed)
      throw InputError::at(
          truth_path, 0, "--warmup",
          "joint " + std::to_string(e.joint + 1) + "'s fault at " + format_significant(e.onset, 6) +
              " s starts within the " + format_number(warmup) +
              " s warm-up, whose start-up alarms would count as its detection: "
              "give a --warmup of at most " +
              format_significant(e.onset - d.t(0), 6) + " s (the onset less the first sample)");
}

void warn_if_stream_covers_part(const Diagnosis& d, const JointLog& truth, const Evaluation& ev,
                                const char* verb) {
  if (d.log != "-" || truth.samples() == 0) return;
  const long n = truth.samples(), last = ev.truth_rows_covered - 1;
  const long skipped = ev.truth_rows_covered - ev.scored_samples;
  const bool none = ev.scored_samples == 0;
  if (last + 1 < n) {
    std::string after;  // joints with a fault after the diagnosis ends
    int joints = 0;
    for (long j = 0; j < truth.fault.rows(); ++j)
      for (long k = last + 1; k < n; ++k)
        if (truth.fault(j, k) != 0.0) {
          after += (joints++ ? ", " : "") + std::to_string(j + 1);
          break;
        }
    const std::string end_t = none ? "" : format_number(d.t(ev.scored_samples - 1));
    const std::string end = none ? "has no rows" : "ends at t = " + end_t + " s";
    const std::string unscored =
        after.empty() ? ""
                      : "; the log's fault samples after " + (none ? "its start" : end_t + " s") +
                            " (joint" + (joints > 1 ? "s " : " ") + after + ") are not scored";
    std::fprintf(stderr,
                 "%s: warning: the diagnosis (of a stream) %s, the log at t = %s s: %ld of its %ld "
                 "samples are scored%s\n",
                 verb, end.c_str(), format_number(truth.t(n - 1)).c_str(), ev.scored_samples, n,
                 unscored.c_str());
  }
  if (skipped > 0)
    std::fprintf(stderr,
                 "%s: warning: %ld of the log's samples within the diagnosis (of a stream) have "
                 "no row (samples observe skipped); they are not scored\n",
                 verb, skipped);
}

ObserverKind observer_kind_from(const std::string& name) {
  return name == "sub_optimal" ? ObserverKind::sub_optimal
         : name == "momentum"  ? ObserverKind::momentum
                               : ObserverKind::super_twisting;
}

DecisionKind decision_kind_from(const std::string& name) {
  return name == "adaptive" ? DecisionKind::adaptive
         : name == "motion" ? DecisionKind::motion
         : name == "cusum"  ? DecisionKind::cusum
                            : DecisionKind::threshold;
}

void add_rule_options(CLI::App* sub, RuleOptions& o, bool allow_all) {
  sub->add_option("--model", o.model, "model file (hosmo-model/1)")
      ->required()
      ->check(existing_input());
  sub->add_option("--out,-o", o.out, "observer config to write (hosmo-observer/1)")->required();
  sub->add_option("--observer", o.observer, "super_twisting | sub_optimal | momentum")
      ->capture_default_str()
      ->check(CLI::IsMember({"super_twisting", "sub_optimal", "momentum"}));
  sub->add_option("--discretization", o.discretization, "super_twisting: implicit | explicit")
      ->capture_default_str()
      ->check(CLI::IsMember({"implicit", "explicit"}));
  sub->add_option("--fault-fraction", o.fault_fraction,
                  "largest fault to track, as a fraction of the torque limit (sets L of the "
                  "rule-based gains)")
      ->capture_default_str()
      ->check(number_in(0.01, 2.0));
  sub->add_option("--filter-stages", o.filter_stages,
                  "eq. (16) low-pass on the injection: 1 (the paper's first order) | 2 (two "
                  "stages in cascade, the same time constant p each: a sharper cut for the "
                  "chattering Sub-Optimal injection)")
      ->capture_default_str()
      ->check(filter_stages_rule());
  std::vector<std::string> kinds = {"threshold", "adaptive", "motion", "cusum"};
  if (allow_all) kinds.push_back("all");
  sub->add_option("--decision", o.decision,
                  std::string("how the fault estimate becomes alarms: threshold (the paper's "
                              "fixed T_i, eq. 19) | adaptive (T0 + c·sqrt(σ² + [Φ Cov Φᵀ]_ii), "
                              "from the model's covariance) | motion (T0 + kv|q̇| + ka‖q̈‖) | "
                              "cusum (two-sided CUSUM on Δτ̂/T_i less a slow bias estimate)") +
                      (allow_all ? " | all (tunes each on the same runs, writes each, and the "
                                   "best on the hold-out runs to --out)"
                                 : ""))
      ->capture_default_str()
      ->check(CLI::IsMember(kinds));
}

void check_rule_options(const CLI::App& sub, const RuleOptions& o) {
  if (sub.count("--discretization") > 0 && o.observer != "super_twisting")
    throw CLI::ValidationError(
        "--discretization is the Super-Twisting observer's (the observer is " + o.observer +
        "): give --observer super_twisting, or drop it");
}

ObserverConfig rule_start(const ModelFile& model, const RuleOptions& o) {
  ObserverConfig c = rule_based_config(
      model, observer_kind_from(o.observer),
      o.discretization == "explicit" ? Discretization::explicit_euler : Discretization::implicit,
      o.fault_fraction);
  c.filter_stages = o.filter_stages;
  if (o.decision != "all") start_decision(c, decision_kind_from(o.decision), model);
  return c;
}

void add_export(CLI::App& app, Action& action) {
  struct Options {
    RuleOptions rule;
    std::vector<std::string> calibrate;
    double margin = 1.2, warmup = kStartupTransient;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "export",
      "Writes a deployable observer config with rule-based gains (Levant: λ = 1.5√L, α = 1.1L, "
      "L from the model and the torque limits) and thresholds calibrated as the paper does: "
      "margin × peak |Δτ̂| on fault-free logs.\n"
      "Example: hosmo export --model model.yaml --out observer.yaml --calibrate "
      "datasets/comau/excitation.csv");
  add_rule_options(sub, o->rule);
  CLI::Option* calibrate =
      sub->add_option("--calibrate", o->calibrate, "fault-free logs for the thresholds")
          ->check(existing_input());
  // Given without --calibrate they were ignored (the thresholds come from the noise then).
  sub->add_option("--margin", o->margin, "thresholds = margin × peak fault-free |Δτ̂|")
      ->capture_default_str()
      ->check(number_in(1.0, 100.0))
      ->needs(calibrate);
  sub->add_option("--warmup", o->warmup,
                  "seconds of each calibration log not used (the start-up transient)")
      ->capture_default_str()
      ->check(non_negative_number())
      ->needs(calibrate);
  sub->add_flag("--quiet,-q", o->quiet, "no summary on stderr");
  sub->callback([&action, o, sub] {
    check_rule_options(*sub, o->rule);
    action = [o]() -> int {
      OutputPlan plan;
      plan.input(o->rule.model);
      for (const auto& f : o->calibrate) plan.input(f);
      plan.output(o->rule.out, "--out");
      plan.check();
      if (o->rule.decision != "threshold" && o->calibrate.empty())
        throw InputError("--decision " + o->rule.decision +
                         " needs --calibrate LOG.csv: its thresholds are calibrated on "
                         "fault-free logs");
      const ModelFile m = load_model(o->rule.model);
      ObserverConfig c = rule_start(m, o->rule);
      ObserverProvenance p;
      p.tool_version = HOSMO_VERSION;
      p.model_file = o->rule.model;
      p.model_sha256 = sha256_file(o->rule.model);
      p.rule =
          "Levant gains from L = max(B^-1)_ii (fault_fraction*tau_max + 3 sigma_noise), "
          "fault_fraction " +
          std::to_string(o->rule.fault_fraction);
      if (!o->calibrate.empty()) {
        std::vector<JointLog> logs;
        for (const auto& f : o->calibrate) {
          logs.push_back(read_log(f, c.robot, 16));
          check_sample_times(logs.back(), c.robot, c.sample_time);
          p.calibration.push_back({f, sha256_file(f), logs.back().samples()});
        }
        calibrate_thresholds(c, logs, o->margin, o->warmup);
        p.threshold_margin = o->margin;
        p.rule += "; thresholds = margin x peak fault-free |estimate| after the warm-up";
        if (c.decision.kind != DecisionKind::threshold)
          p.rule += std::string("; decision ") + decision_kind_name(c.decision.kind) +
                    " calibrated to margin x its peak fault-free ratio (docs/observers.md)";
      } else {
        p.rule += "; thresholds = 6 sigma_noise + 2% of tau_max (no calibration logs)";
      }
      std::vector<std::string> inputs = o->calibrate;
      inputs.push_back(o->rule.model);
      save_observer(o->rule.out, c, p, inputs);
      if (o->quiet) return 0;
      std::fprintf(stderr, "export: %s observer, %s decision, thresholds [",
                   observer_kind_name(c.kind), decision_kind_name(c.decision.kind));
      for (long i = 0; i < c.threshold.size(); ++i)
        std::fprintf(stderr, "%s%.4g", i ? ", " : "", c.threshold(i));
      std::fprintf(stderr, "] N·m -> %s\n", o->rule.out.c_str());
      return 0;
    };
  });
}

void add_observe(CLI::App& app, Action& action) {
  struct Options {
    std::string config, out, log, on_nonfinite = "stop";
    double warmup = kStartupTransient;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "observe",
      "Runs the observer over a log, or over standard input as a stream ('-': one line in, one "
      "line out, flushed; Ctrl-C ends the stream and keeps the rows written). Writes t, "
      "alarm1..n (eq. 19), fault_est1..n (eq. 20).\n"
      "Example: hosmo observe --config observer.yaml --out diag.csv datasets/comau/paper_exp.csv\n"
      "Stream:  controller | hosmo observe --config observer.yaml --out - -");
  sub->add_option("--config", o->config, "observer config (hosmo-observer/1)")
      ->required()
      ->check(existing_input());
  sub->add_option("--out,-o", o->out,
                  "diagnosis CSV; '-' for standard output (of a log file, the diagnosis comes "
                  "there once the whole log has been read: a bad sample writes nothing)")
      ->required();
  sub->add_option("--on-nonfinite", o->on_nonfinite,
                  "stream: a sample with NaN/inf is reported on stderr with its line; 'stop' ends "
                  "the stream (exit 2), 'skip' writes no row for it and bridges its period from "
                  "the next sample, as a lost sample (at most " +
                      std::to_string(StampGrid::kMaxGap - 1) + " in a row)")
      ->capture_default_str()
      ->check(CLI::IsMember({"stop", "skip"}));
  sub->add_option("log", o->log, "log (CSV), or '-' for a stream on standard input")
      ->required()
      ->check(existing_input(/*allow_stdin=*/true));
  sub->add_option("--warmup", o->warmup,
                  "seconds at the start whose alarm onsets the summary lists as the start-up "
                  "transient (as export, tune and evaluate leave them out)")
      ->capture_default_str()
      ->check(number_in(0.0, 1e6));
  sub->add_flag("--quiet,-q", o->quiet, "no summary on stderr (warnings still go there)");
  sub->callback([&action, o, sub] {
    if (sub->count("--on-nonfinite") > 0 && o->log != "-")
      throw CLI::ValidationError(
          "--on-nonfinite acts on a stream ('-'): a log file with a non-finite sample is "
          "refused, with its line; to skip such samples, stream the file: hosmo observe "
          "--config CONFIG --on-nonfinite skip --out OUT - < " +
          o->log);
    action = [o]() -> int {
      OutputPlan plan;
      plan.input(o->config);
      plan.input(o->log);
      plan.output(o->out, "--out");
      plan.check();
      if (o->log != "-") check_input_file(o->log);
      const ObserverConfig c = load_observer(o->config);
      if (o->log == "-" && !o->quiet) note_stdin_terminal("observe");
      return observe_lines(c, o->log, o->out, o->on_nonfinite == "stop", o->config,
                           o->quiet ? -1.0 : o->warmup);
    };
  });
}

namespace {

/// The longest stream line read (1 MiB, its '\n' not counted): a row of a log is a few hundred
/// bytes, and a stream without line ends (a device such as /dev/zero, or a
/// binary file) must not fill the memory.
constexpr std::streamsize kMaxStreamLine = 1 << 20;

/// Standard input or a log file in blocks of what has arrived (read(2)),
/// split into lines.  `before_wait` runs before each read, which may wait:
/// the stream writes its pending rows there, so a live stream's row is
/// written as soon as its line is processed, and a log piped in whole is
/// written a block at a time instead of a system call per row.  A file is
/// read a block at a time too, so that a log of hours needs no more memory
/// than one of seconds.
class LogLines {
 public:
  /// `fd` is read (and closed, unless it is standard input); `source` names
  /// it in messages ("<stdin>" or the file's path).
  LogLines(int fd, std::string source, bool is_stdin)
      : fd_(fd), stdin_(is_stdin), source_(std::move(source)) {}
  ~LogLines() {
    if (!stdin_) ::close(fd_);
  }
  LogLines(const LogLines&) = delete;
  LogLines& operator=(const LogLines&) = delete;

  /// Line `line_no` (without its '\n') into `line`; false at the end of the
  /// input or when a stop signal interrupted the wait for it.  A line past
  /// kMaxStreamLine or with a NUL byte is an error.
  template <class BeforeWait>
  bool next(std::string& line, long line_no, BeforeWait&& before_wait) {
    for (;;) {
      const char* first = buf_.data() + begin_;
      const auto* nl = static_cast<const char*>(std::memchr(first, '\n', end_ - begin_));
      if (nl || (eof_ && begin_ < end_)) {
        const char* last = nl ? nl : buf_.data() + end_;
        if (last - first > kMaxStreamLine) break;
        line.assign(first, last);
        begin_ = nl ? static_cast<std::size_t>(nl + 1 - buf_.data()) : end_;
        if (line.find('\0') != std::string::npos)
          throw InputError::at(source_, line_no, "", "binary data (a NUL byte): not a CSV log");
        return true;
      }
      if (eof_) return false;
      if (end_ - begin_ > static_cast<std::size_t>(kMaxStreamLine)) break;  // no '\n' in it
      std::memmove(buf_.data(), first, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
      if (buf_.size() - end_ < kBlock) buf_.resize(buf_.size() + kBlock);
      before_wait();
      const ssize_t got = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
      if (got > 0) {
        end_ += static_cast<std::size_t>(got);
      } else if (got == 0) {
        eof_ = true;
      } else if (errno != EINTR) {
        throw InputError::at(
            source_, line_no, "",
            std::string(stdin_ ? "cannot read standard input: " : "cannot read the file: ") +
                std::strerror(errno));
      } else if (stop_signal() != 0) {
        return false;
      }
    }
    throw InputError::at(source_, line_no, "",
                         "line longer than 1 MiB: not a CSV log (binary data, or no line ends?)");
  }

 private:
  static constexpr std::size_t kBlock = 1 << 16;
  int fd_;
  bool stdin_;  ///< standard input (a log file may be fd 0 when stdin was closed)
  std::string source_;
  std::vector<char> buf_ = std::vector<char>(kBlock);
  std::size_t begin_ = 0, end_ = 0;
  bool eof_ = false;
};

/// A log file's diagnosis written in place ('-', a FIFO, a device) is held
/// until the log has been read to its end, so that a bad sample anywhere
/// writes nothing there.  The first kHeldInMemory bytes are held in memory,
/// the rest in an unnamed temporary file (O_TMPFILE in $TMPDIR, or /tmp),
/// which the system removes when the process ends, however it ends: a log
/// of hours needs no more memory into '-' than one of seconds.
class HeldRows {
 public:
  static constexpr std::size_t kHeldInMemory = 1 << 20;

  HeldRows() = default;
  HeldRows(const HeldRows&) = delete;
  HeldRows& operator=(const HeldRows&) = delete;
  ~HeldRows() {
    if (fd_ >= 0) ::close(fd_);
  }

  /// Takes `bytes` (and clears it).
  void add(std::string& bytes) {
    if (fd_ < 0 && mem_.size() + bytes.size() <= kHeldInMemory) {
      mem_ += bytes;
    } else {
      if (fd_ < 0) open_spill();
      if (const int e = write_fully(fd_, bytes.data(), bytes.size()); e != 0)
        fail(std::strerror(e));
      spilled_ += bytes.size();
    }
    bytes.clear();
  }

  /// Writes what was held, in its order, into `out`.
  void write_to(OutputFile& out) {
    out.write(mem_);
    mem_.clear();
    if (fd_ < 0) return;
    std::string block(std::size_t{1} << 20, '\0');
    for (std::size_t done = 0; done < spilled_;) {
      const ssize_t got = ::pread(fd_, block.data(), block.size(), static_cast<off_t>(done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) fail(got < 0 ? std::strerror(errno) : "it is shorter than what was written");
      out.write(std::string_view(block.data(), static_cast<std::size_t>(got)));
      done += static_cast<std::size_t>(got);
    }
  }

 private:
  void open_spill() {
    const char* env = std::getenv("TMPDIR");
    dir_ = env != nullptr && *env != '\0' ? env : "/tmp";
    fd_ = ::open(dir_.c_str(), O_RDWR | O_TMPFILE | O_EXCL | O_CLOEXEC, 0600);
    if (fd_ < 0 && (errno == EOPNOTSUPP || errno == EISDIR || errno == EINVAL)) {
      // A file system without O_TMPFILE: a named file, unlinked at once.
      std::string name = dir_ + "/.hosmo-observe.XXXXXX";
      fd_ = ::mkostemp(name.data(), O_CLOEXEC);
      if (fd_ >= 0) ::unlink(name.c_str());
    }
    if (fd_ < 0) fail(std::strerror(errno));
  }
  [[noreturn]] void fail(const char* why) const {
    throw std::runtime_error(
        "cannot hold the diagnosis in a temporary file in " + dir_ + " (" + why +
        "); nothing was written. Set TMPDIR to a folder with room, or write to a regular file "
        "(--out FILE)");
  }

  std::string mem_, dir_;
  int fd_ = -1;
  std::size_t spilled_ = 0;
};

}  // namespace

int observe_lines(const ObserverConfig& c, const std::string& log_path, const std::string& out_path,
                  bool stop_on_bad, const std::string& config_path, double summary_warmup) {
  const bool file = log_path != "-";
  const std::string source = file ? log_path : "<stdin>";
  int fd = STDIN_FILENO;
  if (file) {
    // The verb checked it to be a regular file (a FIFO with no writer would
    // block open()); O_NONBLOCK and fstat, as read_csv: what was checked may
    // have been replaced by a FIFO since.
    fd = ::open(log_path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw InputError::at(log_path, 0, "", "cannot open the file for reading");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw InputError::at(log_path, 0, "", "not a regular file");
    }
  }
  LogLines lines(fd, source, !file);
  // Regular files are written atomically (in place at a clean end); '-',
  // FIFOs and devices in place: a stream's rows as they come, a file's
  // diagnosis at its end, so that a bad sample anywhere writes nothing.
  OutputFile out(out_path);
  const bool hold_rows = file && out.in_place();
  // Ctrl-C (or SIGTERM, SIGHUP) ends a live stream: the rows so far are a
  // diagnosis of its start, and a regular file keeps them (exit 128 + sig).
  // A log file's observe ends as any verb does, with nothing written.
  if (!file) install_stream_stop_handlers();
  const int n = c.robot.joints;
  LogStream stream(c.robot, c.sample_time, source,
                   file ? LogStream::Rules::file : LogStream::Rules::stream);
  const int decimals = grid_decimals(c.sample_time);
  std::string line;
  long line_no = 0;
  while (!stream.has_header() && lines.next(line, line_no + 1, [] {}) && stop_signal() == 0)
    stream.feed(line, ++line_no);
  if (stop_signal() != 0) return 128 + stop_signal();  // nothing written yet
  if (!stream.has_header()) {
    const std::string what = file ? "the file" : "the stream";
    throw InputError::at(source, 0, "",
                         line_no == 0 ? "no header row: " + what + " is empty"
                         : file
                             ? "no header row: the file has " + std::to_string(line_no) +
                                   " line(s), all of them comments ('#') or empty"
                             : "no header row: the stream ended after " + std::to_string(line_no) +
                                   " line(s), all of them comments ('#') or empty");
  }
  // The file form's tag, so that a saved stream reads back as a diagnosis.
  std::string buf = diagnosis_head(n, config_path, file ? log_path : "-");
  return with_model(c.robot, [&](const auto& arm) -> int {
    using Arm = std::decay_t<decltype(arm)>;
    constexpr int N = Arm::kJoints;
    using Vec = typename Arm::Vec;
    DiagnoserFor<Arm> dg(c, arm);
    bool started = false;
    Vec q_prev = Vec::Zero(), tau_prev = Vec::Zero();
    double diverged_at = 0.0;
    bool diverged = false;
    // The summary's onsets, counted as alarm_onsets() counts a diagnosis'.
    AlarmOnsetCounter onsets(summary_warmup);
    // A stream writes every row processed before it waits for input, before
    // a notice on stderr (so that, on one terminal or in one file, a notice
    // follows the rows of the samples before it), and before it ends, on an
    // error too (a consumer of '-' or a FIFO gets each row that was
    // processed, as with a write per row).  A file's rows go out a block at
    // a time into the temporary file, or all at its end in place.
    HeldRows held;
    const auto flush = [&] {
      if (hold_rows) return held.add(buf);
      if (!buf.empty()) out.write(buf);
      buf.clear();
    };
    try {
      while (lines.next(line, line_no + 1, flush)) {
        if (stop_signal() != 0) break;  // the line the signal cut into is not read
        const LogStream::Line kind = stream.feed(line, ++line_no);
        if (kind == LogStream::Line::non_finite) {  // a stream's only (a file refuses it)
          flush();  // a notice comes after the rows of the samples before it
          std::fprintf(
              stderr, "observe: <stdin>:%ld: non-finite sample in field '%s' %s\n", line_no,
              stream.bad_field().c_str(),
              stop_on_bad ? "(stopping)" : "(skipped: its period is bridged from the next sample)");
          if (stop_on_bad) return 2;
          continue;
        }
        if (kind != LogStream::Line::sample) continue;
        const Vec q = stream.q(), tau = stream.tau();
        if (!started) {
          dg.reset(q);
          started = true;
        }
        // Lost samples (a jittered-stamp robot): the missing periods, q and τ
        // interpolated from the previous sample.
        dg.bridge(q_prev, tau_prev, q, tau, stream.steps());
        q_prev = q;
        tau_prev = tau;
        if (dg.step(q, tau) == ObserverStatus::diverged) {
          if (file) {
            if (!diverged) diverged_at = stream.t();
            diverged = true;
          } else {
            flush();
            std::fprintf(stderr, "observe: <stdin>:%ld: observer diverged, reset\n", line_no);
          }
          dg.reset(q);
        }
        onsets.add(stream.t(), dg.alarms());
        if (!all_finite(dg.fault_estimate())) {
          if (!file)
            throw std::runtime_error("<stdin>:" + std::to_string(line_no) +
                                     ": the fault estimate is not finite; refusing to write it "
                                     "(non-finite)");
          const double t = stream.t();
          for (int i = 0; i < N; ++i)
            if (!std::isfinite(dg.fault_estimate()(i)))
              throw non_finite_write_error("fault_est" + std::to_string(i + 1),
                                           static_cast<std::size_t>(onsets.samples()),
                                           dg.fault_estimate()(i), &t);
        }
        append_diagnosis_row(buf, stream.t(), decimals, N, dg.alarms().data(),
                             dg.fault_estimate().data());
        if (buf.size() >= (1u << 16)) flush();
      }
    } catch (...) {
      try {
        if (!file) flush();
      } catch (...) {  // the first error is the one to report
      }
      throw;
    }
    if (file && onsets.samples() < 2)
      throw InputError::at(
          source, 0, "",
          "has " + std::to_string(onsets.samples()) + " samples, at least 2 are needed");
    if (hold_rows) {
      held.add(buf);
      held.write_to(out);
    } else {
      flush();
    }
    out.commit();
    if (const int sig = stop_signal(); sig != 0) {
      std::fprintf(stderr,
                   "observe: stopped by signal %d (%s) after %ld input line(s); %s holds every "
                   "row written\n",
                   sig, strsignal(sig), line_no,
                   out_path == "-" ? "standard output" : out_path.c_str());
      return 128 + sig;
    }
    if (summary_warmup >= 0)
      print_observe_summary(onsets.samples(), onsets.onsets(), onsets.first_time(), summary_warmup,
                            out_path);
    if (diverged)
      std::fprintf(stderr, "observe: warning: the observer diverged at t = %g s and was reset\n",
                   diverged_at);
    return 0;
  });
}

void add_evaluate(CLI::App& app, Action& action) {
  struct Options {
    std::string diag, truth, robot;
    EvaluationOptions eo;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "evaluate",
      "Scores a diagnosis against a log's true faults: per fault event the detection delay, "
      "isolation and estimation NRMSE after settling; false alarms and cross-alarm time.\n"
      "Example: hosmo evaluate --diag diag.csv --truth datasets/comau/paper_exp.csv --json");
  sub->add_option("--diag", o->diag, "diagnosis CSV from observe")
      ->required()
      ->check(existing_input());
  sub->add_option("--truth", o->truth, "log with fault1..n columns")
      ->required()
      ->check(existing_input());
  sub->add_option("--warmup", o->eo.warmup, "seconds not scored at the start")
      ->capture_default_str()
      ->check(non_negative_number());
  sub->add_option("--settle", o->eo.settle, "seconds after onset before the estimate is scored")
      ->capture_default_str()
      ->check(non_negative_number());
  sub->add_option("--recovery", o->eo.recovery, "seconds after a fault's end its joint may alarm")
      ->capture_default_str()
      ->check(non_negative_number());
  sub->add_option("--cross-window", o->eo.cross_window,
                  "seconds after another joint's onset/end counted as cross-alarm")
      ->capture_default_str()
      ->check(non_negative_number());
  sub->add_flag("--json", o->json, "JSON on stdout instead of the table");
  sub->callback([&action, o] {
    action = [o]() -> int {
      const Diagnosis d = read_diagnosis(o->diag);
      const int n = static_cast<int>(d.alarm.rows());
      const JointLog truth = read_truth_log(o->truth, n);
      warn_unless_diagnosed_log(d, o->truth, "evaluate");
      const Evaluation ev = evaluate(d, truth, o->eo);
      check_no_fault_in_warmup(d, ev, o->truth, o->eo.warmup);
      warn_if_stream_covers_part(d, truth, ev, "evaluate");
      if (o->json) {
        Json j;
        j.begin_object().string("format", "hosmo-evaluation/1").begin_array("events");
        for (const auto& e : ev.events) {
          j.begin_object()
              .integer("joint", e.joint + 1)
              .number("onset_s", e.onset)
              .number("end_s", e.end)
              .number("peak_Nm", e.peak)
              .boolean("detected", e.detection_delay >= 0);
          // Not detected, not scored: null (a NaN is written as null).
          const double none = std::numeric_limits<double>::quiet_NaN();
          j.number("detection_delay_s", e.detection_delay >= 0 ? e.detection_delay : none)
              .boolean("isolated", e.isolated)
              .number("nrmse", e.nrmse >= 0 ? e.nrmse : none)
              .end_object();
        }
        j.end_array().begin_array("false_alarms");
        for (int i = 0; i < n; ++i) j.integer(ev.false_alarms(i));
        j.end_array().begin_array("false_alarm_time_s");
        for (int i = 0; i < n; ++i) j.number(ev.false_alarm_time(i));
        j.end_array().begin_array("cross_alarm_time_s");
        for (int i = 0; i < n; ++i) j.number(ev.cross_alarm_time(i));
        j.end_array().integer("missed", ev.missed()).end_object();
        std::printf("%s\n", j.text().c_str());
      } else {
        std::printf("%-6s %9s %9s %9s %12s %9s %8s\n", "joint", "onset_s", "end_s", "peak_Nm",
                    "delay_ms", "isolated", "nrmse");
        for (const auto& e : ev.events) {
          // An estimate not scored (no sample after --settle within the
          // event) is "-", as JSON's null; it printed the sentinel -1.
          char nrmse[32] = "-";
          if (e.nrmse >= 0) std::snprintf(nrmse, sizeof nrmse, "%.3f", e.nrmse);
          std::printf("%-6d %9.3f %9.3f %9.3g %12s %9s %8s\n", e.joint + 1, e.onset, e.end, e.peak,
                      e.detection_delay >= 0 ? delay_ms(e.detection_delay).c_str() : "missed",
                      e.isolated ? "yes" : "no", nrmse);
        }
        for (int i = 0; i < n; ++i)
          std::printf(
              "joint %d: %d false alarm(s), %.3f s false-alarm time, %.3f s cross-alarm time\n",
              i + 1, ev.false_alarms(i), ev.false_alarm_time(i), ev.cross_alarm_time(i));
      }
      return 0;
    };
  });
}

}  // namespace hosmo::cli
