/// @file
/// The hosmo program end to end: help, version, exit codes, and that bad
/// input leaves no output file behind.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/io/diagnosis_file.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/observer.hpp"
#include "numerics.hpp"
#include "scratch.hpp"

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int code;
  std::string output;  // stdout and stderr together
};

/// What the shell command `cmd` writes on its standard output, and its
/// wait status (-1 when it could not be started).
std::string shell_output(const std::string& cmd, int& status) {
  status = -1;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  if (p == nullptr) return out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  status = pclose(p);
  return out;
}

RunResult run(const std::string& args) {
  int status = -1;
  std::string out = shell_output(std::string(HOSMO_BINARY) + " " + args + " 2>&1", status);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// A bundled scenario (configs/scenarios/<name>) written to `to` with its
/// robot path made absolute and each (from, to) edit applied once.
void write_scenario_copy(const fs::path& to, const std::string& name,
                         std::vector<std::pair<std::string, std::string>> edits) {
  std::string s = slurp(config("configs/scenarios/" + name));
  edits.insert(edits.begin(), {"../robots/", config("configs/robots/")});
  for (const auto& [from, with] : edits) {
    const auto at = s.find(from);
    if (at == std::string::npos)
      ADD_FAILURE() << name << " has no '" << from << "'";
    else
      s.replace(at, from.size(), with);
  }
  std::ofstream(to) << s;
}

/// The "numerics:" line of `hosmo --version` (tests/numerics.hpp).
std::string binary_numerics() {
  const std::string v = run("--version").output;
  const std::size_t at = v.find("\nnumerics: ");
  if (at == std::string::npos) return "";
  const std::size_t from = at + 11;
  return v.substr(from, v.find('\n', from) - from);
}

TEST(Cli, HelpAndVersion) {
  const RunResult h = run("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("simulate"), std::string::npos);
  const RunResult v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("hosmo 0."), std::string::npos);
  // The numerics that decide the last bits: the library's fingerprint.
  EXPECT_NE(v.output.find("\nnumerics: Eigen vectors of "), std::string::npos) << v.output;
  EXPECT_NE(binary_numerics().find(", libm "), std::string::npos) << v.output;
  const RunResult s = run("simulate --help");
  EXPECT_EQ(s.code, 0);
  EXPECT_NE(s.output.find("Example:"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("simulate").code, 2);
}

// A run that leaves the robot file's speeds is written, with a warning that
// names the joint (the bundled iiwa fault run with the excitation's wrist
// gains: docs/spatial.md §9).
TEST(Cli, SimulateWarnsWhenTheMotionLeavesTheJointLimits) {
  const fs::path out = hosmo::test::scratch_path("cli_soft.csv");
  const fs::path sc = hosmo::test::scratch_path("cli_soft.yaml");
  write_scenario_copy(
      sc, "iiwa_faults.yaml",
      {{"14400, 14400, 14400]", "400, 400, 400]"}, {"240, 240, 240]", "40, 40, 40]"}});
  const RunResult r = run("simulate " + sc.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_NE(r.output.find("simulate: warning: " + sc.string() +
                          ": the motion leaves the robot file's joint limits (a real arm would "
                          "stop)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("\n  joint 6: speed "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("joint 5:"), std::string::npos) << r.output;
  // The bundled run stays within them: no warning.
  const RunResult b = run("simulate " + config("configs/scenarios/iiwa_faults.yaml") + " --out " +
                          out.string() + " --quiet");
  EXPECT_EQ(b.code, 0) << b.output;
  EXPECT_EQ(b.output.find("joint limits"), std::string::npos) << b.output;
  fs::remove(out);
  fs::remove(sc);
}

TEST(Cli, SimulateWritesALog) {
  const fs::path out = hosmo::test::scratch_path("cli_sim.csv");
  fs::remove(out);
  const fs::path sc = hosmo::test::scratch_path("cli_short.yaml");
  write_scenario_copy(sc, "paper_exp.yaml", {{"duration: 13", "duration: 0.5"}});
  const RunResult r = run("simulate " + sc.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  // paper_exp's faults start at 3, 6 and 9 s, after this run's end: each
  // is named, since none of them acts.
  EXPECT_NE(r.output.find("warning: " + sc.string() +
                          ": faults[0] (joint 1) starts at 3 s, at or after the run's end "
                          "(duration 0.5 s): it never acts"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("faults[2] (joint 3) starts at 9 s"), std::string::npos) << r.output;
  std::ifstream in(out);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "# format: hosmo-log/1");
  // Every stamp k·h at the resolution of the 1 ms grid: "0.009", never
  // "0.009000000000000001" (k·h in binary), and at the right instant.
  std::string line;
  long k = -1, rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    const std::string t = line.substr(0, line.find(','));
    ++k, ++rows;
    const auto dot = t.find('.');
    EXPECT_TRUE(dot == std::string::npos || t.size() - dot - 1 <= 3) << t;
    EXPECT_EQ(std::stod(t), std::stod(std::to_string(k) + "e-3")) << t;
  }
  EXPECT_EQ(rows, 501);
  fs::remove(out);
  fs::remove(sc);
}

TEST(Cli, BadScenarioExitsTwoAndWritesNothing) {
  const fs::path dir = hosmo::test::scratch_dir("cli_bad");
  std::ifstream in(config("configs/scenarios/paper_exp.yaml"));
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  s.replace(s.find("joint: 3"), 8, "joint: 4");
  s.replace(s.find("../robots/"), 10, config("configs/robots/"));
  std::ofstream(dir / "bad.yaml") << s;
  const RunResult r =
      run("simulate " + (dir / "bad.yaml").string() + " --out " + (dir / "out.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("bad.yaml:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("joint 4 does not exist"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(Cli, RefusesToOverwriteTheScenario) {
  const fs::path dir = hosmo::test::scratch_dir("cli_ow");
  fs::copy(config("configs/robots/comau_smart3.yaml"), dir / "comau_smart3.yaml");
  std::ifstream in(config("configs/scenarios/paper_exp.yaml"));
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  s.replace(s.find("../robots/"), 10, "");
  s.replace(s.find("duration: 13"), 12, "duration: 0.1");
  std::ofstream(dir / "sc.yaml") << s;
  const std::string before = s;
  const RunResult r =
      run("simulate " + (dir / "sc.yaml").string() + " --out " + (dir / "sc.yaml").string());
  EXPECT_EQ(r.code, 2) << r.output;
  std::ifstream again(dir / "sc.yaml");
  std::string after((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
  EXPECT_EQ(after, before);
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST(Cli, IdentifyWritesAModelThatPredictReads) {
  const fs::path dir = hosmo::test::scratch_dir("cli_ident");
  const std::string robot = config("configs/robots/comau_smart3.yaml");
  const std::string log = config("datasets/comau/paper_exp.csv");
  const auto r = run("identify --robot " + robot + " --out " + (dir / "m.yaml").string() +
                     " --quiet " + config("datasets/comau/excitation.csv") + " --validate " + log);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto p = run("predict --model " + (dir / "m.yaml").string() + " --out " +
                     (dir / "p.csv").string() + " " + log);
  EXPECT_EQ(p.code, 0) << p.output;
  EXPECT_NE(p.output.find("relative torque error"), std::string::npos);
  std::ifstream in(dir / "p.csv");
  std::string line;
  std::getline(in, line);  // comment
  std::getline(in, line);
  std::getline(in, line);
  std::getline(in, line);
  EXPECT_EQ(line, "t,tau1,tau2,tau3,tau_pred1,tau_pred2,tau_pred3");
  // The Monte Carlo runs (a block bootstrap here) give the same model, byte
  // for byte, on one thread and on two; --json is one tagged object with
  // the deviations in full.
  const std::string mc = "identify --quiet --robot " + robot + " --monte-carlo 6 --json " +
                         config("datasets/comau/excitation.csv") + " --out ";
  const auto one = run(mc + (dir / "mc1.yaml").string() + " -j 1");
  const auto two = run(mc + (dir / "mc2.yaml").string() + " -j 2");
  ASSERT_EQ(one.code, 0) << one.output;
  ASSERT_EQ(two.code, 0) << two.output;
  EXPECT_EQ(slurp(dir / "mc1.yaml"), slurp(dir / "mc2.yaml"));
  EXPECT_EQ(one.output, two.output);
  EXPECT_EQ(one.output.rfind("{\"format\": \"hosmo-identify/1\", \"method\": \"ml\"", 0), 0u)
      << one.output;
  EXPECT_NE(one.output.find("\"noise_variance_Nm2\": ["), std::string::npos);
  EXPECT_NE(one.output.find("\"monte_carlo\": {\"kind\": \"bootstrap\", \"runs\": 6"),
            std::string::npos)
      << one.output;
  fs::remove_all(dir);
}

TEST(Cli, IdentifyBadInputsExitTwoAndWriteNothing) {
  const fs::path dir = hosmo::test::scratch_dir("cli_ident_bad");
  const std::string out = (dir / "m.yaml").string();
  const std::string comau = config("configs/robots/comau_smart3.yaml");
  struct Case {
    std::string args, expect;
  };
  std::ofstream(dir / "short.csv")
      << "t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n";
  {
    // Stamped in ms: 1000 × the robot file's sample_time, a unit error.
    std::ofstream ms(dir / "ms.csv");
    ms << "t,q1,q2,q3,tau1,tau2,tau3\n";
    for (int k = 0; k < 200; ++k) ms << k << ",0,0,0,0,0,0\n";
    // A Panda log without dq, for a robot file whose sensors.velocity is measured.
    std::ofstream nodq(dir / "nodq.csv");
    nodq << "t,q1,q2,q3,q4,q5,q6,q7,tau1,tau2,tau3,tau4,tau5,tau6,tau7\n";
    for (int k = 0; k < 2000; ++k) nodq << k * 0.001 << ",0,0,0,-1,0,1,0,0,0,0,0,0,0,0\n";
  }
  const std::vector<Case> cases = {
      // A 2-joint robot file for a 3-joint log: its columns do not match.
      {"--robot " + config("configs/robots/double_pendulum.yaml") + " " +
           config("datasets/comau/paper_exp.csv"),
       "field 'time': required column is missing"},
      {"--robot " + comau + " --cutoff 600 " + config("datasets/comau/paper_exp.csv"),
       "not below Nyquist"},
      {"--robot " + comau + " " + (dir / "short.csv").string(), "at least 16 are needed"},
      {"--robot " + comau + " --extras friction " + config("datasets/comau/paper_exp.csv"),
       "unknown extra 'friction'"},
      {"--robot " + config("configs/robots/franka_panda.yaml") + " " + (dir / "nodq.csv").string(),
       "nodq.csv: field 'dq': the log has no velocity columns, which the robot file's "
       "sensors.velocity: measured"},
      {"--robot " + comau + " " + (dir / "ms.csv").string(),
       "ms.csv:2: field 't': the median time step 1000 ms of column 't' is 1000 × the robot "
       "file's sample_time 1 ms"},
  };
  for (const auto& c : cases) {
    const auto r = run("identify --out " + out + " " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(dir);
}

// Real data (datasets/double_pendulum): fitted with the defaults on
// trajectory_01, the run of smaller joint-2 motion and lower speeds, the
// model predicts trajectory_00's measured torques no worse than the lab's
// published parameters do on the same preprocessing (docs/identification.md,
// "Real data: the double pendulum"; 0.315 against 0.351 when measured).
double relative_torque_error(const std::string& output) {
  // predict --json (hosmo-predict/1) on stdout.
  EXPECT_EQ(output.rfind("{\"format\": \"hosmo-predict/1\"", 0), 0u) << output;
  const std::string key = "\"relative_error_total\": ";
  const std::size_t at = output.find(key);
  if (at == std::string::npos) return -1.0;
  return std::stod(output.substr(at + key.size()));
}

TEST(Cli, DoublePendulumFitOnTheSmallerRunPredictsTheWiderOneNoWorseThanThePublishedModel) {
  const fs::path dir = hosmo::test::scratch_dir("cli_dp");
  const std::string robot = config("configs/robots/double_pendulum.yaml"),
                    fit = config("datasets/double_pendulum/trajectory_01.csv"),
                    held_out = config("datasets/double_pendulum/trajectory_00.csv"),
                    model = (dir / "m.yaml").string(), pred = (dir / "p.csv").string();
  auto r = run("identify -q --robot " + robot + " --torque-sampled --out " + model + " " + fit);
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("predict -q --json --model " + model + " --torque-sampled --out " + pred + " " +
          held_out);
  ASSERT_EQ(r.code, 0) << r.output;
  const double identified = relative_torque_error(r.output);
  // The published parameters, through the same (default) preprocessing.
  r = run("predict -q --json --robot " + robot + " --torque-sampled --out " + pred + " " +
          held_out);
  ASSERT_EQ(r.code, 0) << r.output;
  const double published = relative_torque_error(r.output);
  ASSERT_GT(identified, 0.0);
  ASSERT_GT(published, 0.0);
  EXPECT_LT(identified, published);  // strictly: a copy of the nominal values would tie
  std::printf("double pendulum 01 -> 00: identified %.4f, published %.4f\n", identified, published);
  fs::remove_all(dir);
}

// A --validate log that is also a fit log (here through a symbolic link)
// gives no held-out figures: said, and the model is still written.
TEST(Cli, IdentifyWarnsWhenAValidationLogIsAFitLog) {
  const std::string log = config("datasets/comau/excitation.csv");
  const fs::path link = hosmo::test::scratch_path("cli_fit_link.csv");
  const fs::path out = hosmo::test::scratch_path("cli_fit_model.yaml");
  fs::remove(link);
  fs::create_symlink(log, link);
  const auto r =
      run("identify -q --extras none --robot " + config("configs/robots/comau_smart3.yaml") +
          " --out " + out.string() + " " + log + " --validate " + link.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(
      r.output.find("identify: warning: --validate " + link.string() + " is also a log of the fit"),
      std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(out));
  fs::remove(link);
  fs::remove(out);
}

// A log with more joints than the robot file (the Panda's excitation given
// with the COMAU robot) is most likely a mix-up: identify (and every
// reader of logs) says so; a log of the robot's own joints gets no warning.
TEST(Cli, ALogOfAnotherArmIsWarnedAbout) {
  const fs::path out = hosmo::test::scratch_path("cli_other_arm.yaml");
  const std::string comau = config("configs/robots/comau_smart3.yaml");
  auto r = run("identify -q --extras none --robot " + comau + " --out " + out.string() + " " +
               config("datasets/panda/excitation.csv"));
  EXPECT_NE(r.output.find("hosmo: warning: " + config("datasets/panda/excitation.csv") +
                          " has joint columns past the 3 joints of the robot file " + comau +
                          " (q4, tau4): is it a log of another arm?"),
            std::string::npos)
      << r.output;
  // evaluate reads its truth for the diagnosis's joints: it says so too.
  const fs::path diag = hosmo::test::scratch_path("cli_other_arm_diag.csv");
  ASSERT_EQ(run("identify -q --robot " + comau + " --out " + out.string() + " " +
                config("datasets/comau/excitation.csv"))
                .code,
            0);
  const fs::path obs = hosmo::test::scratch_path("cli_other_arm_obs.yaml");
  ASSERT_EQ(run("export -q --model " + out.string() + " --out " + obs.string()).code, 0);
  ASSERT_EQ(run("observe -q --config " + obs.string() + " --out " + diag.string() + " " +
                config("datasets/comau/paper_exp.csv"))
                .code,
            0);
  r = run("evaluate --diag " + diag.string() + " --truth " + config("datasets/panda/faults.csv"));
  EXPECT_EQ(r.code, 2) << r.output;  // and it is not the diagnosed log
  EXPECT_NE(r.output.find(" has joint columns past the 3 joints of the diagnosis (q4, tau4)"),
            std::string::npos)
      << r.output;
  fs::remove(diag);
  fs::remove(obs);
  r = run("identify -q --extras none --robot " + comau + " --out " + out.string() + " " +
          config("datasets/comau/excitation.csv"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("past the robot's"), std::string::npos) << r.output;
  fs::remove(out);
}

TEST(Cli, ExciteWritesATrajectory) {
  const fs::path out = hosmo::test::scratch_path("cli_traj.yaml");
  fs::remove(out);
  const auto r = run("excite --robot " + config("configs/robots/comau_smart3.yaml") +
                     " --max-evals 300 --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  std::ifstream in(out);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(s.find("format: hosmo-trajectory/1"), std::string::npos);
  EXPECT_NE(s.find("kind: fourier"), std::string::npos);
  fs::remove(out);
  // A fast motion: every candidate is scaled into the acceleration limits,
  // so the design meets them, but it hardly moves; said, with the way out.
  const auto fast = run("excite --robot " + config("configs/robots/comau_smart3.yaml") +
                        " --base-frequency 20 --max-evals 100 --out " + out.string());
  EXPECT_EQ(fast.code, 0) << fast.output;
  EXPECT_NE(fast.output.find("excite: warning: joint(s) 1 ("), std::string::npos) << fast.output;
  EXPECT_NE(fast.output.find(" move over less than 10 % of their --range: their velocity or "
                             "acceleration limit binds at --base-frequency 20 Hz; a lower "
                             "--base-frequency makes a motion that travels further"),
            std::string::npos)
      << fast.output;
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;  // 0.1 Hz: it travels
  // --extras none is the default, named as identify names it: the same file.
  const fs::path none = hosmo::test::scratch_path("cli_traj_none.yaml");
  const auto named = run("excite --robot " + config("configs/robots/comau_smart3.yaml") +
                         " --max-evals 300 --extras none --out " + none.string());
  EXPECT_EQ(named.code, 0) << named.output;
  const auto again = run("excite --robot " + config("configs/robots/comau_smart3.yaml") +
                         " --max-evals 300 --out " + out.string());
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(slurp(out), slurp(none));
  fs::remove(none);
  fs::remove(out);
  // No feasible design: gravity alone is past joint 2's (here 5 N·m) torque
  // limit. The message names the limit it misses most and the way out.
  const fs::path weak = hosmo::test::scratch_path("cli_weak_comau.yaml");
  {
    std::ifstream in(config("configs/robots/comau_smart3.yaml"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("torque_limits: [1825, 528, 71]"), 30, "torque_limits: [1825, 5, 71]");
    std::ofstream(weak) << text;
  }
  const auto f = run("excite --robot " + weak.string() + " --max-evals 100 --out " + out.string());
  EXPECT_EQ(f.code, 1) << f.output;
  EXPECT_NE(f.output.find("the worst excess is over joint 2's torque limit (90 %)"),
            std::string::npos)
      << f.output;
  EXPECT_NE(f.output.find("or give --no-torque-limits; nothing written"), std::string::npos)
      << f.output;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(weak);
}

}  // namespace

namespace {

TEST(Cli, ExportObserveEvaluateAndStream) {
  const fs::path dir = hosmo::test::scratch_dir("cli_obs");
  const std::string m = (dir / "m.yaml").string(), obs = (dir / "obs.yaml").string(),
                    diag = (dir / "diag.csv").string();
  const std::string exc = config("datasets/comau/excitation.csv"),
                    run_log = config("datasets/comau/paper_exp.csv");
  ASSERT_EQ(run("identify -q --robot " + config("configs/robots/comau_smart3.yaml") + " --out " +
                m + " " + exc)
                .code,
            0);
  auto r = run("export --model " + m + " --out " + obs + " --calibrate " + exc);
  ASSERT_EQ(r.code, 0) << r.output;
  // observe's summary lists the onsets of the start-up transient, as long as --warmup says.
  r = run("observe --warmup 0 --config " + obs + " --out " + diag + " " + run_log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("start-up transient"), std::string::npos) << r.output;
  r = run("observe --config " + obs + " --out " + diag + " " + run_log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("in the start-up transient (the first 1 s"), std::string::npos)
      << r.output;
  r = run("evaluate --json --diag " + diag + " --truth " + run_log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("{\"format\": \"hosmo-evaluation/1\", \"events\": [{\"joint\": 1, "
                           "\"onset_s\": ",
                           0),
            0u)
      << r.output;
  EXPECT_NE(r.output.find("\"detection_delay_s\": 0.0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"false_alarm_time_s\": [0, 0, 0]"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  // The warm-up counts from the first sample: the same run with its stamps
  // 1000 s later scores no false alarm either (its start-up transient was
  // scored as false alarms, evaluate comparing the warm-up with t itself).
  {
    std::ifstream src(run_log);
    std::ofstream dst(dir / "late.csv");
    std::string line;
    while (std::getline(src, line)) {
      if (!line.empty() && line[0] != '#' && line[0] != 't') {
        const std::size_t comma = line.find(',');
        char stamp[32];
        std::snprintf(stamp, sizeof stamp, "%.3f", std::stod(line.substr(0, comma)) + 1000.0);
        line = stamp + line.substr(comma);
      }
      dst << line << '\n';
    }
  }
  const std::string late = (dir / "late.csv").string(),
                    late_diag = (dir / "late_diag.csv").string();
  ASSERT_EQ(run("observe -q --config " + obs + " --out " + late_diag + " " + late).code, 0);
  r = run("evaluate --json --diag " + late_diag + " --truth " + late);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("\"false_alarms\": [0, 0, 0]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"missed\": 0"), std::string::npos) << r.output;
  // An estimate not scored (a settling time longer than every event) is
  // "-" in the table, null in JSON: the table printed the sentinel -1.000.
  r = run("evaluate --settle 1e6 --diag " + diag + " --truth " + run_log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("-1.000"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("yes        -\n"), std::string::npos) << r.output;
  r = run("evaluate --json --settle 1e6 --diag " + diag + " --truth " + run_log);
  EXPECT_NE(r.output.find("\"nrmse\": null"), std::string::npos) << r.output;
  // Another log of the same samples and stamps is scored, with a warning:
  // the diagnosis's '# log:' line names its own, and this is another file.
  r = run("evaluate --json --diag " + diag + " --truth " +
          config("datasets/comau/slow_faults.csv"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("evaluate: warning: the diagnosis was observed on " + run_log),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("\"missed\": 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"false_alarms\": [0, 0, 0]"), std::string::npos) << r.output;
  // Stream: the same rows through stdin give the same estimates as the file run.
  r = run("observe -q --config " + obs + " --out - - < " + run_log);
  ASSERT_EQ(r.code, 0) << r.output.substr(0, 400);
  std::ifstream in(diag);
  std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string body = file.substr(file.find("t,alarm1"));
  EXPECT_EQ(r.output.substr(r.output.find("t,alarm1")), body);
  // ...under the file form's format tag.
  EXPECT_EQ(r.output.rfind("# format: hosmo-diagnosis/1\n# config: " + obs + "\n# log: -\nt,", 0),
            0u)
      << r.output.substr(0, 200);
  // At its end the stream prints the file run's summary (the stream once
  // printed none); -q silences it.
  {
    const std::string s_diag = (dir / "stream.csv").string();
    const RunResult streamed =
        run("observe --config " + obs + " --out " + s_diag + " - < " + run_log);
    ASSERT_EQ(streamed.code, 0) << streamed.output;
    const RunResult filed = run("observe --config " + obs + " --out " + s_diag + " " + run_log);
    ASSERT_EQ(filed.code, 0) << filed.output;
    EXPECT_EQ(streamed.output, filed.output);
    EXPECT_NE(streamed.output.find(" alarm onsets -> " + s_diag + "\n"), std::string::npos)
        << streamed.output;
    EXPECT_NE(streamed.output.find("in the start-up transient (the first 1 s"), std::string::npos)
        << streamed.output;
    EXPECT_EQ(run("observe -q --config " + obs + " --out " + s_diag + " - < " + run_log).output,
              "");
  }
  // Every decision kind: the stream gives the file run's alarms and
  // estimates, row for row.
  for (const char* kind : {"adaptive", "motion", "cusum"}) {
    const std::string k_obs = (dir / (std::string(kind) + ".yaml")).string(),
                      k_diag = (dir / (std::string(kind) + ".csv")).string();
    r = run("export --decision " + std::string(kind) + " --model " + m + " --out " + k_obs +
            " --calibrate " + exc);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(slurp(k_obs).find(std::string("kind: ") + kind), std::string::npos);
    ASSERT_EQ(run("observe -q --config " + k_obs + " --out " + k_diag + " " + run_log).code, 0);
    r = run("observe -q --config " + k_obs + " --out - - < " + run_log);
    ASSERT_EQ(r.code, 0) << r.output.substr(0, 400);
    const std::string k_file = slurp(k_diag);
    EXPECT_EQ(r.output.substr(r.output.find("t,alarm1")), k_file.substr(k_file.find("t,alarm1")))
        << kind;
    // ...and the abrupt §VII faults are all found.
    r = run("evaluate --json --diag " + k_diag + " --truth " + run_log);
    EXPECT_NE(r.output.find("\"missed\": 0"), std::string::npos) << kind << r.output;
  }
  // A decision that needs calibration logs says so.
  r = run("export --decision adaptive --model " + m + " --out " + (dir / "nolog.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("needs --calibrate"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "nolog.yaml"));
  // A non-finite sample in a stream is reported with its line and stops it.
  std::ofstream(dir / "bad.csv")
      << "t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,600,50,3\n0.001,0,nan,0,600,50,3\n";
  r = run("observe --config " + obs + " --out - - < " + (dir / "bad.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("<stdin>:3: non-finite sample"), std::string::npos) << r.output;
  // With --on-nonfinite skip, a NaN sample of the §VII run writes no row
  // and its period is bridged from the next sample (it once ended the
  // stream there: "time step 2 ms differs from the config's sample_time").
  // The rows before it are the file run's; evaluate matches the stream's
  // rows to the log's by stamp and finds every fault.
  {
    std::ifstream src(run_log);
    std::ofstream dst(dir / "one_nan.csv");
    std::string line;
    for (int data = -1; std::getline(src, line);) {
      if (!line.empty() && line[0] != '#' && ++data == 500) {  // t = 0.499: q1 is NaN
        const std::size_t a = line.find(',') + 1;
        line.replace(a, line.find(',', a) - a, "nan");
      }
      dst << line << '\n';
    }
  }
  const std::string nan_log = (dir / "one_nan.csv").string(),
                    skip_diag = (dir / "skip.csv").string();
  r = run("observe --on-nonfinite skip --config " + obs + " --out " + skip_diag + " - < " +
          nan_log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(":506: non-finite sample in field 'q1' (skipped: its period is "
                          "bridged from the next sample)"),
            std::string::npos)
      << r.output;
  // On one pipe (stdout and stderr together, as on a terminal), the notice
  // comes after the row of the sample before it and before the next one's;
  // it once came first, with the rows of its block written after it.
  r = run("observe -q --on-nonfinite skip --config " + obs + " --out - - < " + nan_log);
  ASSERT_EQ(r.code, 0) << r.output.substr(0, 400);
  {
    const std::size_t before = r.output.find("\n0.498,"), notice = r.output.find(":506: non-f"),
                      after = r.output.find("\n0.5,");
    ASSERT_NE(before, std::string::npos);
    ASSERT_NE(notice, std::string::npos);
    ASSERT_NE(after, std::string::npos);
    EXPECT_LT(before, notice);
    EXPECT_LT(notice, after);
    EXPECT_EQ(r.output.rfind('\n', notice), r.output.find('\n', before + 1)) << "not the next line";
  }
  const std::string skipped = slurp(skip_diag), whole = slurp(diag);
  EXPECT_EQ(std::count(skipped.begin(), skipped.end(), '\n') + 1,
            std::count(whole.begin(), whole.end(), '\n'));
  // The header and the 499 rows before the NaN sample.
  const auto head = [](const std::string& s) {
    const std::size_t from = s.find("t,alarm1");
    std::size_t at = from;
    for (int k = 0; k < 500; ++k) at = s.find('\n', at) + 1;
    return s.substr(from, at - from);
  };
  EXPECT_EQ(head(skipped), head(whole));
  EXPECT_NE(whole.find("\n0.499,"), std::string::npos);
  EXPECT_EQ(skipped.find("\n0.499,"), std::string::npos);
  r = run("evaluate --json --diag " + skip_diag + " --truth " + run_log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("\"missed\": 0"), std::string::npos) << r.output;
  // ... and says that the skipped sample is not scored.
  EXPECT_NE(r.output.find("evaluate: warning: 1 of the log's samples within the diagnosis (of a "
                          "stream) have no row (samples observe skipped)"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("ends at"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"false_alarms\": [0, 0, 0]"), std::string::npos) << r.output;
  // More than 49 skipped in a row is a lost signal, not a gap to bridge.
  std::ofstream(dir / "nans.csv") << "t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,600,50,3\n";
  {
    std::ofstream more(dir / "nans.csv", std::ios::app);
    for (int k = 1; k <= 50; ++k) more << k * 1e-3 << ",0,nan,0,600,50,3\n";
    more << "0.051,0,0,0,600,50,3\n";
  }
  r = run("observe --on-nonfinite skip --config " + obs + " --out - - < " +
          (dir / "nans.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("<stdin>:53: field 't': 50 non-finite samples in a row were skipped"),
            std::string::npos)
      << r.output;
  // A config of another format version is refused.
  std::ofstream(dir / "v2.yaml") << "format: hosmo-observer/2\n";
  r = run("observe --config " + (dir / "v2.yaml").string() + " --out " + (dir / "x.csv").string() +
          " " + run_log);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("expected 'hosmo-observer/1'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
  fs::remove_all(dir);
}

/// Appends what `fd` gives until its end (a child's stderr, through a pipe).
void append_until_eof(int fd, std::string& s) {
  std::array<char, 4096> buf{};
  for (ssize_t n; (n = ::read(fd, buf.data(), buf.size())) > 0;)
    s.append(buf.data(), static_cast<std::size_t>(n));
}

/// The COMAU model identified from the bundled excitation into `dir`, and
/// `export`'s rule-based observer from it into `obs`.
void export_comau_observer(const fs::path& dir, const std::string& obs) {
  const std::string m = (dir / "m.yaml").string();
  ASSERT_EQ(run("identify -q --robot " + config("configs/robots/comau_smart3.yaml") + " --out " +
                m + " " + config("datasets/comau/excitation.csv"))
                .code,
            0);
  ASSERT_EQ(run("export -q --model " + m + " --out " + obs).code, 0);
}

/// No temporary file left in `dir`.
void expect_no_temporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

/// `s` without its lines that contain `part`.
std::string without_lines(const std::string& s, const std::string& part) {
  std::istringstream in(s);
  std::string out, line;
  while (std::getline(in, line))
    if (line.find(part) == std::string::npos) out += line + '\n';
  return out;
}

// identify and predict read a log from standard input ('-') as they read
// the file: the same model and prediction, but for the name of the log.
TEST(Cli, IdentifyAndPredictReadALogFromStandardInput) {
  const fs::path dir = hosmo::test::scratch_dir("cli_stdin");
  const std::string robot = config("configs/robots/comau_smart3.yaml"),
                    excitation = config("datasets/comau/excitation.csv"),
                    log = config("datasets/comau/paper_exp.csv"), m = (dir / "m.yaml").string(),
                    ms = (dir / "ms.yaml").string();
  ASSERT_EQ(run("identify -q --robot " + robot + " --out " + m + " " + excitation).code, 0);
  RunResult r = run("identify -q --robot " + robot + " --out " + ms + " - < " + excitation);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("terminal"), std::string::npos) << r.output;  // a file, not a terminal
  const std::string file_model = slurp(m), stdin_model = slurp(ms);
  EXPECT_NE(stdin_model.find("file: \"-\""), std::string::npos);
  EXPECT_NE(file_model, stdin_model);
  EXPECT_EQ(without_lines(file_model, "file:"), without_lines(stdin_model, "file:"));
  // The digest is of the text read: the file's.
  const auto digest = [](const std::string& s) {
    const std::size_t a = s.find("sha256: ");
    return a == std::string::npos ? std::string() : s.substr(a, 72);
  };
  EXPECT_FALSE(digest(file_model).empty());
  EXPECT_EQ(digest(file_model), digest(stdin_model));
  const std::string p = (dir / "p.csv").string(), ps = (dir / "ps.csv").string();
  ASSERT_EQ(run("predict -q --model " + m + " --out " + p + " " + log).code, 0);
  r = run("predict -q --model " + m + " --out " + ps + " - < " + log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(slurp(ps).find("# log: -\n"), std::string::npos);
  EXPECT_EQ(without_lines(slurp(p), "# log:"), without_lines(slurp(ps), "# log:"));
  // A terminal on standard input (a forgotten pipe): predict says that it
  // waits for a log.  The test holds the terminal (a pseudo-terminal, not
  // the child's controlling one), reads the note, then hangs up: the log
  // read is empty, refused with exit 2, and nothing is written.
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave_name = ::ptsname(master);
  int from_child[2];
  ASSERT_EQ(::pipe(from_child), 0);
  const std::string pt = (dir / "pt.csv").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int slave = ::open(slave_name.c_str(), O_RDWR | O_NOCTTY);
    if (slave < 0) ::_exit(126);
    ::dup2(slave, STDIN_FILENO);
    ::dup2(from_child[1], STDERR_FILENO);
    for (int fd : {slave, master, from_child[0], from_child[1]}) ::close(fd);
    ::execl(HOSMO_BINARY, HOSMO_BINARY, "predict", "--model", m.c_str(), "--out", pt.c_str(), "-",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(from_child[1]);
  std::string err;
  std::array<char, 4096> buf{};
  while (err.find("Ctrl-D") == std::string::npos) {
    const ssize_t n = ::read(from_child[0], buf.data(), buf.size());
    if (n <= 0) break;
    err.append(buf.data(), static_cast<std::size_t>(n));
  }
  EXPECT_NE(err.find("predict: reading the log from standard input, a terminal: paste it and end "
                     "with Ctrl-D"),
            std::string::npos)
      << err;
  ::close(master);  // the hang-up: the read ends
  append_until_eof(from_child[0], err);
  ::close(from_child[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << err;
  EXPECT_EQ(WEXITSTATUS(status), 2) << err;
  EXPECT_NE(err.find("<stdin>: no header row: standard input is empty"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(pt));
  fs::remove_all(dir);
}

// Ctrl-C ends a live stream, not its diagnosis: the rows written so far are
// kept in the regular --out file (it was removed with the temporary file,
// and a session's diagnosis lost), and observe exits with 128 + SIGINT.
// Deterministic: the test holds the stream's pipe open, waits until the
// rows it sent are written, then signals.
// observe reads a log file line by line (the stream's reader, under the
// file's rules), so that a long log needs no more memory than a short one.
// Its diagnosis must be the library's replay() of the whole log, read by
// read_log(): every alarm and every estimate to the bit, every stamp to the
// grid's decimals. On the Panda's fault run (jittered stamps, lost samples
// bridged) with both bundled observers, and on the COMAU §VII run.
TEST(Cli, ObservingALogFileIsTheLibrarysReplayOfTheWholeLog) {
  const fs::path dir = hosmo::test::scratch_dir("cli_obs_replay");
  const std::string comau_obs = (dir / "comau.yaml").string(), m = (dir / "m.yaml").string();
  ASSERT_EQ(run("identify -q --robot " + config("configs/robots/comau_smart3.yaml") + " --out " +
                m + " " + config("datasets/comau/excitation.csv"))
                .code,
            0);
  ASSERT_EQ(run("export -q --model " + m + " --out " + comau_obs).code, 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {config("configs/observers/panda_super_twisting.yaml"), config("datasets/panda/faults.csv")},
      {config("configs/observers/panda_momentum.yaml"), config("datasets/panda/faults.csv")},
      {comau_obs, config("datasets/comau/paper_exp.csv")}};
  for (const auto& [obs, log_path] : cases) {
    const std::string diag = (dir / "diag.csv").string();
    const RunResult r = run("observe -q --config " + obs + " --out " + diag + " " + log_path);
    ASSERT_EQ(r.code, 0) << r.output;
    const hosmo::ObserverConfig c = hosmo::load_observer(obs);
    hosmo::JointLog log = hosmo::read_log(log_path, c.robot, 2, /*motion_only=*/true);
    hosmo::check_sample_times(log, c.robot, c.sample_time);
    const hosmo::Diagnosis want = hosmo::replay(c, log);
    const hosmo::Diagnosis got = hosmo::read_diagnosis(diag);
    ASSERT_EQ(got.t.size(), want.t.size()) << obs;
    ASSERT_EQ(got.fault_estimate.rows(), c.robot.joints);
    long differ = 0;
    for (long k = 0; k < want.t.size(); ++k) {
      differ += std::abs(got.t(k) - want.t(k)) > 0.5e-3 * c.sample_time ||
                got.alarm.col(k) != want.alarm.col(k) ||
                got.fault_estimate.col(k) != want.fault_estimate.col(k);
      if (differ == 1 && (got.fault_estimate.col(k) != want.fault_estimate.col(k)))
        ADD_FAILURE() << obs << ": first differing row " << k << ": "
                      << got.fault_estimate.col(k).transpose() << " against "
                      << want.fault_estimate.col(k).transpose();
    }
    EXPECT_EQ(differ, 0) << obs;
    EXPECT_GT(want.alarm.sum(), 0) << obs;  // the faults were found: not a run of zeros
    // Into '-' the same bytes.  The Panda diagnoses (1.9 MB) are longer than
    // what observe holds in memory (1 MiB): the rest waits in a temporary
    // file until the log has been read.
    const std::string file_bytes = slurp(diag);
    int status = -1;
    const std::string piped = shell_output(std::string(HOSMO_BINARY) + " observe -q --config " +
                                               obs + " --out - " + log_path + " 2>/dev/null",
                                           status);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    EXPECT_TRUE(piped == file_bytes) << obs << ": " << piped.size() << " bytes into '-', "
                                     << file_bytes.size() << " into a file";
  }
  // A bad sample after the first MiB of rows writes nothing to '-' either.
  {
    const fs::path late = dir / "late_panda.csv";
    std::string row = "99,nan";
    for (int k = 0; k < 27; ++k) row += ",0";
    std::ofstream(late) << slurp(config("datasets/panda/faults.csv")) << row << "\n";
    int status = -1;
    EXPECT_EQ(shell_output(std::string(HOSMO_BINARY) + " observe -q --config " +
                               config("configs/observers/panda_super_twisting.yaml") + " --out - " +
                               late.string() + " 2>/dev/null",
                           status),
              "");
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
  }
  // A temporary folder that cannot hold the rest: a failure (exit 1) that
  // names it, and nothing on standard output.
  {
    int status = -1;
    const std::string cmd = "TMPDIR=" + (dir / "no_such_folder").string() + " " +
                            std::string(HOSMO_BINARY) + " observe -q --config " +
                            config("configs/observers/panda_super_twisting.yaml") + " --out - " +
                            config("datasets/panda/faults.csv");
    EXPECT_EQ(shell_output(cmd + " 2>/dev/null", status), "");
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
    const std::string err = shell_output(cmd + " 2>&1 >/dev/null", status);
    EXPECT_NE(err.find("cannot hold the diagnosis in a temporary file in " +
                       (dir / "no_such_folder").string()),
              std::string::npos)
        << err;
  }
  // Blank lines before the header and at the end are a file's (read_log
  // skips them): the same rows.
  const std::string text = slurp(config("datasets/comau/paper_exp.csv"));
  const std::size_t header_at = text.find("\nt,") + 1;
  const fs::path blanks = dir / "blanks.csv";
  std::ofstream(blanks) << text.substr(0, header_at) << "  \n\t\n\n"
                        << text.substr(header_at) << "\n \n\n";
  const std::string d1 = (dir / "d1.csv").string(), d2 = (dir / "d2.csv").string();
  ASSERT_EQ(run("observe -q --config " + comau_obs + " --out " + d1 + " " +
                config("datasets/comau/paper_exp.csv"))
                .code,
            0);
  RunResult r = run("observe -q --config " + comau_obs + " --out " + d2 + " " + blanks.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string s1 = slurp(d1), s2 = slurp(d2);
  EXPECT_EQ(s1.substr(s1.find("\nt,")), s2.substr(s2.find("\nt,")));
  // A bad sample at a log's end writes nothing, also to standard output
  // (the rows before it are held back: a reader of '-' sees no diagnosis
  // of a log that is refused).
  const fs::path late = dir / "late_nan.csv";
  std::ofstream(late) << text << "13.001,nan,0,0,0,0,0,0,0,0\n";
  int status = -1;
  EXPECT_EQ(shell_output(std::string(HOSMO_BINARY) + " observe -q --config " + comau_obs +
                             " --out - " + late.string() + " 2>/dev/null",
                         status),
            "");
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
  r = run("observe -q --config " + comau_obs + " --out " + d2 + " " + late.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(
                "late_nan.csv:" + std::to_string(std::count(text.begin(), text.end(), '\n') + 1) +
                ": field 'q1': 'nan' is not a finite number"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(slurp(d2), s2);  // the earlier diagnosis is kept
  fs::remove_all(dir);
}

TEST(Cli, AnInterruptedStreamKeepsItsRows) {
  const fs::path dir = hosmo::test::scratch_dir("cli_sigint");
  const std::string obs = (dir / "obs.yaml").string(), out = (dir / "diag.csv").string(),
                    log = config("datasets/comau/paper_exp.csv");
  ASSERT_NO_FATAL_FAILURE(export_comau_observer(dir, obs));
  std::string head;  // the log's comments, header and 500 samples
  {
    std::ifstream in(log);
    std::string line;
    for (int data = -1; data < 500 && std::getline(in, line);) {
      if (!line.empty() && line[0] != '#') ++data;
      head += line + '\n';
    }
  }
  int to_child[2], from_child[2];
  ASSERT_EQ(::pipe(to_child), 0);
  ASSERT_EQ(::pipe(from_child), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::dup2(to_child[0], STDIN_FILENO);
    ::dup2(from_child[1], STDERR_FILENO);
    for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]}) ::close(fd);
    ::execl(HOSMO_BINARY, HOSMO_BINARY, "observe", "--config", obs.c_str(), "--out", out.c_str(),
            "-", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(to_child[0]);
  ::close(from_child[1]);
  ASSERT_EQ(::write(to_child[1], head.data(), head.size()), static_cast<ssize_t>(head.size()));
  // The rows go to a temporary file next to --out until the stream ends.
  const auto rows_written = [&] {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(".diag.csv.tmp.", 0) != 0) continue;
      const std::string s = slurp(e.path());
      return std::count(s.begin(), s.end(), '\n') - 4;  // less the tag lines and the header
    }
    return std::ptrdiff_t{0};
  };
  for (int k = 0; k < 3000 && rows_written() < 500; ++k) ::usleep(10000);
  ASSERT_EQ(rows_written(), 500);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  std::string err;
  append_until_eof(from_child[0], err);
  ::close(to_child[1]);
  ::close(from_child[0]);
  ASSERT_TRUE(WIFEXITED(status)) << err;
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT) << err;
  EXPECT_NE(err.find("observe: stopped by signal 2"), std::string::npos) << err;
  // The kept file is the stream's first 500 rows, as the whole stream writes them.
  const RunResult whole = run("observe --config " + obs + " --out - - < " + log);
  ASSERT_EQ(whole.code, 0);
  const std::string kept = slurp(out);
  ASSERT_FALSE(kept.empty());
  const std::size_t start = whole.output.find("t,alarm1");
  ASSERT_NE(start, std::string::npos);
  std::size_t end = start;
  for (int k = 0; k < 501; ++k) end = whole.output.find('\n', end) + 1;  // header, 500 rows
  EXPECT_EQ(kept.substr(kept.find("t,alarm1")), whole.output.substr(start, end - start));
  expect_no_temporaries(dir);
  // evaluate scores the kept rows and says how much of the log they cover;
  // the whole stream's diagnosis gets no such warning.
  RunResult r = run("evaluate --diag " + out + " --truth " + log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(
      r.output.find("evaluate: warning: the diagnosis (of a stream) ends at t = 0.499 s, "
                    "the log at t = 13 s: 500 of its 13001 samples are scored; the log's fault "
                    "samples after 0.499 s (joints 1, 2, 3) are not scored"),
      std::string::npos)
      << r.output;
  const std::string all = (dir / "all.csv").string();
  ASSERT_EQ(run("observe --config " + obs + " --out " + all + " - < " + log).code, 0);
  r = run("evaluate --diag " + all + " --truth " + log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(Cli, ALiveStreamWritesEachRowBeforeItsNextLineComes) {
  // A controller writes one sample a period and waits: each row must come
  // out before the next line goes in (the stream reads what has arrived in
  // blocks and writes its rows before it waits).
  const fs::path dir = hosmo::test::scratch_dir("cli_live");
  const std::string obs = (dir / "obs.yaml").string();
  ASSERT_NO_FATAL_FAILURE(export_comau_observer(dir, obs));
  std::vector<std::string> lines;  // the log's header and its first 5 samples
  {
    std::ifstream in(config("datasets/comau/paper_exp.csv"));
    std::string line;
    while (lines.size() < 6 && std::getline(in, line))
      if (!line.empty() && line[0] != '#') lines.push_back(line + '\n');
  }
  int to_child[2], from_child[2];
  ASSERT_EQ(::pipe(to_child), 0);
  ASSERT_EQ(::pipe(from_child), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::dup2(to_child[0], STDIN_FILENO);
    ::dup2(from_child[1], STDOUT_FILENO);
    for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]}) ::close(fd);
    ::execl(HOSMO_BINARY, HOSMO_BINARY, "observe", "-q", "--config", obs.c_str(), "--out", "-", "-",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(to_child[0]);
  ::close(from_child[1]);
  std::string got;
  // Reads the child's output until it holds `rows` lines after the header
  // (at most 20 s: a stream that waits for more input never gets there).
  const auto rows_after_header = [&](int rows) {
    for (int k = 0; k < 2000; ++k) {
      const std::size_t h = got.find("t,alarm1");
      if (h != std::string::npos &&
          std::count(got.begin() + static_cast<long>(h), got.end(), '\n') >= rows + 1)
        return true;
      pollfd p{from_child[0], POLLIN, 0};
      if (::poll(&p, 1, 10) == 1) {
        char buf[4096];
        const ssize_t n = ::read(from_child[0], buf, sizeof buf);
        if (n <= 0) return false;
        got.append(buf, static_cast<std::size_t>(n));
      }
    }
    return false;
  };
  // Samples 3 and 4 come with an empty line after them (which the stream
  // skips): it may not hold their rows back.
  lines[3] += "\n";
  lines[4] += "\r\n";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    ASSERT_EQ(::write(to_child[1], lines[i].data(), lines[i].size()),
              static_cast<ssize_t>(lines[i].size()));
    if (i > 0) {
      ASSERT_TRUE(rows_after_header(static_cast<int>(i))) << "row " << i << ":\n" << got;
    }
  }
  ::close(to_child[1]);
  append_until_eof(from_child[0], got);
  ::close(from_child[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // The rows are the file run's first five.
  std::string log_head;
  for (std::size_t i = 0; i < lines.size(); ++i)
    log_head += lines[i].substr(0, lines[i].find('\n') + 1);
  std::ofstream(dir / "head.csv") << log_head;
  const RunResult file_run =
      run("observe -q --config " + obs + " --out - " + (dir / "head.csv").string());
  ASSERT_EQ(file_run.code, 0) << file_run.output;
  EXPECT_EQ(got.substr(got.find("t,alarm1")),
            file_run.output.substr(file_run.output.find("t,alarm1")));
  fs::remove_all(dir);
}

TEST(Cli, AStreamLineOfOneMebibyteIsReadAndALongerOneIsRefused) {
  const fs::path dir = hosmo::test::scratch_dir("cli_long_line");
  const std::string obs = (dir / "obs.yaml").string();
  ASSERT_NO_FATAL_FAILURE(export_comau_observer(dir, obs));
  // A sample whose first field is padded with blanks (which a field may
  // have) to a line of exactly 2^20 characters, then one character more.
  const std::string header = "t,q1,q2,q3,tau1,tau2,tau3\n";
  const std::string rest = ",0.1,0.2,0.3,1,2,3";
  for (const std::size_t length : {std::size_t{1} << 20, (std::size_t{1} << 20) + 1}) {
    std::string line = "0" + std::string(length - 1 - rest.size(), ' ') + rest;
    ASSERT_EQ(line.size(), length);
    const fs::path log = dir / ("l" + std::to_string(length) + ".csv");
    std::ofstream(log) << header << line << "\n0.001,0.1,0.2,0.3,1,2,3\n";
    const RunResult r = run("observe -q --config " + obs + " --out - - < " + log.string());
    if (length == std::size_t{1} << 20) {
      EXPECT_EQ(r.code, 0) << r.output.substr(0, 300);
      EXPECT_NE(r.output.find("\n0.001,"), std::string::npos) << r.output.substr(0, 300);
    } else {
      EXPECT_EQ(r.code, 2);
      EXPECT_NE(r.output.find("<stdin>:2: line longer than 1 MiB"), std::string::npos)
          << r.output.substr(0, 300);
    }
  }
  fs::remove_all(dir);
}

/// The `observer:` section of a config (gains, filters, thresholds).
std::string observer_section(const fs::path& p) {
  const std::string s = slurp(p);
  const auto a = s.find("observer:"), b = s.find("provenance:");
  return a == std::string::npos || b == std::string::npos ? "" : s.substr(a, b - a);
}

/// The paper's nine-parameter COMAU model (--extras none), identified from
/// the bundled excitation into `model`.
void identify_nine_parameter_model(const std::string& model) {
  ASSERT_EQ(
      run("identify --quiet --extras none --robot " + config("configs/robots/comau_smart3.yaml") +
          " --out " + model + " " + config("datasets/comau/excitation.csv"))
          .code,
      0);
}

/// A `hosmo tune` child whose stderr is a pseudo-terminal (so that its
/// progress line is redrawn as it goes) and whose stdout is `out`.
struct TuneChild {
  pid_t pid = -1;
  int master = -1;
  std::string err;  ///< what it wrote to stderr so far

  TuneChild(const std::vector<std::string>& args, const std::string& out) {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    const std::string slave_name = ::ptsname(master);
    pid = ::fork();
    if (pid != 0) return;
    const int slave = ::open(slave_name.c_str(), O_RDWR | O_NOCTTY);
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (slave < 0 || fd < 0) ::_exit(126);
    ::dup2(slave, STDERR_FILENO);
    ::dup2(fd, STDOUT_FILENO);
    ::close(slave);
    ::close(fd);
    ::close(master);
    std::vector<char*> argv{const_cast<char*>(HOSMO_BINARY), const_cast<char*>("tune")};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(HOSMO_BINARY, argv.data());
    ::_exit(127);
  }
  /// Reads stderr until it holds `part` (true) or ends (false).
  bool wait_for(const std::string& part) {
    std::array<char, 4096> buf{};
    while (err.find(part) == std::string::npos) {
      const ssize_t n = ::read(master, buf.data(), buf.size());
      if (n <= 0) return false;  // EIO once the child has closed the terminal
      err.append(buf.data(), static_cast<std::size_t>(n));
    }
    return true;
  }
  /// Reads the rest of stderr and reaps the child: its wait status.
  int finish() {
    append_until_eof(master, err);  // to EIO: the child has closed the terminal
    ::close(master);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
  }
};

// Ctrl-C during a long tune stops the search at the end of its evaluation,
// keeps the evaluations made, and writes the best config of them, marked as
// such; a second signal quits without writing; a signal before the search
// (during the simulation) writes nothing.
TEST(Cli, ASignalStopsTuneAndTheBestConfigSoFarIsWritten) {
  const fs::path dir = hosmo::test::scratch_dir("cli_tune_stop");
  const std::string model = (dir / "model.yaml").string();
  ASSERT_NO_FATAL_FAILURE(identify_nine_parameter_model(model));
  const std::string small = config("tests/data/tuning_small.yaml");
  const std::string out = (dir / "tuned.yaml").string(), hist = (dir / "h.csv").string();
  // --resume gives a stopped tune's K evaluations back: the result is an
  // uninterrupted tune's, byte for byte.  (A budget whose global phase, 60 %,
  // holds the K evaluations: the global phase's points do not depend on the
  // budget, and --resume checks each.)
  const auto expect_resumed_as_uninterrupted = [&](const std::string& history, int k) {
    const std::string t = "tune -q --model " + model + " --scenarios " + small + " --max-evals " +
                          std::to_string((k + 1) * 5 / 3 + 10) + " --out ";
    const RunResult fresh =
        run(t + (dir / "fresh.yaml").string() + " --history " + (dir / "fresh.csv").string());
    ASSERT_EQ(fresh.code, 0) << fresh.output;
    const RunResult resumed = run(t + (dir / "resumed.yaml").string() + " --history " +
                                  (dir / "resumed.csv").string() + " --resume " + history);
    ASSERT_EQ(resumed.code, 0) << resumed.output;
    EXPECT_EQ(slurp(dir / "resumed.yaml"), slurp(dir / "fresh.yaml"));
    EXPECT_EQ(slurp(dir / "resumed.csv"), slurp(dir / "fresh.csv"));
  };
  {
    TuneChild c({"--model", model, "--scenarios", small, "--max-evals", "1000000", "--out", out,
                 "--history", hist, "--json"},
                (dir / "summary.json").string());
    ASSERT_GT(c.pid, 0);
    ASSERT_TRUE(c.wait_for("evaluations, best J")) << c.err;  // the search is on
    ASSERT_EQ(::kill(c.pid, SIGINT), 0);
    const int status = c.finish();
    ASSERT_TRUE(WIFEXITED(status)) << c.err;
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT) << c.err;
    EXPECT_NE(c.err.find("tune: stopping at the end of this evaluation; the best config so far "
                         "will be written (a second signal quits without writing)"),
              std::string::npos)
        << c.err;
    const std::string said = "tune: stopped by signal 2 (Interrupt) after ";
    const std::size_t at = c.err.find(said);
    ASSERT_NE(at, std::string::npos) << c.err;
    const int k = std::stoi(c.err.substr(at + said.size()));
    EXPECT_GT(k, 0);
    EXPECT_LT(k, 1000000);
    const std::string how =
        "by signal 2 (Interrupt) after " + std::to_string(k) + " of 1000000 evaluations";
    EXPECT_NE(c.err.find(how + "; the summary and " + out + " are of those"), std::string::npos)
        << c.err;
    EXPECT_NE(c.err.find("tune: super_twisting, " + std::to_string(k) + " evaluations in"),
              std::string::npos)
        << c.err;
    // The config, its history and its summary say so, and agree.
    EXPECT_NE(slurp(out).find("    stopped: " + how + "\n"), std::string::npos);
    EXPECT_NE(slurp(out).find("    evaluations: " + std::to_string(k) + "\n"), std::string::npos);
    EXPECT_NE(slurp(dir / "summary.json").find("\"stopped\": \"" + how + "\""), std::string::npos);
    const std::string h = slurp(hist);
    EXPECT_NE(h.find("# stopped " + how + "\nevaluation,objective,best,ln_alpha1,"),
              std::string::npos);
    EXPECT_NE(h.find("\n" + std::to_string(k) + ","), std::string::npos);
    EXPECT_EQ(h.find("\n" + std::to_string(k + 1) + ","), std::string::npos);
    // A config that deploys as any other.
    const RunResult obs =
        run("observe -q --config " + out + " --out " + (dir / "diag.csv").string() + " " +
            config("datasets/comau/paper_exp.csv"));
    EXPECT_EQ(obs.code, 0) << obs.output;
    expect_no_temporaries(dir);
    ASSERT_NO_FATAL_FAILURE(expect_resumed_as_uninterrupted(hist, k));
  }
  {
    // Killed outright (SIGKILL: no handler runs): the last checkpoint of
    // --history holds the evaluations up to it, and --resume continues.
    const std::string killed = (dir / "killed.csv").string();
    TuneChild c({"--model", model, "--scenarios", small, "--max-evals", "1000000", "--out",
                 (dir / "killed.yaml").string(), "--history", killed, "--checkpoint", "0.05"},
                (dir / "killed.json").string());
    ASSERT_GT(c.pid, 0);
    ASSERT_TRUE(c.wait_for("evaluations, best J")) << c.err;
    for (int i = 0; i < 3000 && !fs::exists(killed); ++i) ::usleep(20000);
    ASSERT_TRUE(fs::exists(killed)) << "no checkpoint within 60 s";
    ASSERT_EQ(::kill(c.pid, SIGKILL), 0);
    const int status = c.finish();
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << c.err;
    EXPECT_FALSE(fs::exists(dir / "killed.yaml"));
    const std::string h = slurp(killed);
    const std::string said = "\n# checkpoint after ";
    const std::size_t at = h.find(said);
    ASSERT_NE(at, std::string::npos) << h.substr(0, 300);
    const int k = std::stoi(h.substr(at + said.size()));
    EXPECT_NE(h.find(" of 1000000 evaluations (the tune was still running; --resume continues it)\n"
                     "evaluation,objective,best,"),
              std::string::npos);
    EXPECT_NE(h.find("\n" + std::to_string(k) + ","), std::string::npos);
    EXPECT_EQ(h.find("\n" + std::to_string(k + 1) + ","), std::string::npos);
    ASSERT_NO_FATAL_FAILURE(expect_resumed_as_uninterrupted(killed, k));
    // A SIGKILL during a checkpoint's write leaves its temporary behind (no
    // handler runs; about one kill in a hundred, at a checkpoint every 50 ms):
    // the next write to the same file removes it.
    const RunResult again =
        run("tune -q --model " + model + " --scenarios " + small + " --max-evals 1 --out " +
            (dir / "again.yaml").string() + " --history " + killed);
    ASSERT_EQ(again.code, 0) << again.output;
    expect_no_temporaries(dir);
  }
  {
    // Two signals at once (the child stopped while they arrive): the
    // second quits without writing.
    const std::string out2 = (dir / "twice.yaml").string();
    TuneChild c({"--model", model, "--scenarios", small, "--max-evals", "1000000", "--out", out2},
                (dir / "twice.json").string());
    ASSERT_GT(c.pid, 0);
    ASSERT_TRUE(c.wait_for("evaluations, best J")) << c.err;
    ASSERT_EQ(::kill(c.pid, SIGSTOP), 0);
    ASSERT_EQ(::kill(c.pid, SIGINT), 0);
    ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
    ASSERT_EQ(::kill(c.pid, SIGCONT), 0);
    const int status = c.finish();
    ASSERT_TRUE(WIFSIGNALED(status)) << c.err;
    EXPECT_TRUE(WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM) << WTERMSIG(status);
    EXPECT_FALSE(fs::exists(out2));
    expect_no_temporaries(dir);
  }
  {
    // A signal while the runs are simulated: nothing has been tuned, and
    // nothing is written (the default set's 102 runs take about a second).
    const std::string out3 = (dir / "early.yaml").string();
    TuneChild c(
        {"--model", model, "--scenarios", config("configs/tuning/comau_default.yaml"),
         "--max-evals", "1000000", "--out", out3, "--history", (dir / "early.csv").string()},
        (dir / "early.json").string());
    ASSERT_GT(c.pid, 0);
    ASSERT_TRUE(c.wait_for("tune: simulating")) << c.err;
    ASSERT_EQ(::kill(c.pid, SIGINT), 0);
    const int status = c.finish();
    ASSERT_TRUE(WIFEXITED(status)) << c.err;
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT) << c.err;
    EXPECT_NE(c.err.find("tune: stopped by signal 2 (Interrupt) before the search began; nothing "
                         "written"),
              std::string::npos)
        << c.err;
    EXPECT_FALSE(fs::exists(out3));
    EXPECT_FALSE(fs::exists(dir / "early.csv"));
    expect_no_temporaries(dir);
  }
  fs::remove_all(dir);
}

// tune --resume: a stopped tune's history (its first rows: see the signal
// test above and tests/campaign.sh) makes the uninterrupted tune's outputs,
// and a history of another tune is refused, naming where it parts.
TEST(Cli, TuneResumesFromAStoppedTunesHistory) {
  const fs::path dir = hosmo::test::scratch_dir("cli_tune_resume");
  const std::string model = (dir / "model.yaml").string();
  ASSERT_NO_FATAL_FAILURE(identify_nine_parameter_model(model));
  const std::string base = "tune --model " + model + " --scenarios " +
                           config("tests/data/tuning_small.yaml") + " --threads 2 ";
  const std::string t = base + "--max-evals 40 ";
  auto path = [&dir](const std::string& f) { return (dir / f).string(); };
  const RunResult whole = run(t + "-q --out " + path("whole.yaml") + " --history " +
                              path("whole.csv") + " --scores " + path("whole_scores.csv"));
  ASSERT_EQ(whole.code, 0) << whole.output;
  const std::string h = slurp(dir / "whole.csv");
  // The header, then rows 0..40: each row's point in the optimiser's coordinates.
  const std::size_t header = h.find("evaluation,objective,best,ln_alpha1,lambda_ratio1,a1,");
  ASSERT_NE(header, std::string::npos) << h;
  ASSERT_NE(h.find("\n40,"), std::string::npos);
  // The first K rows, as a stopped tune writes them (with its note).
  auto stopped_after = [&](int k) {
    std::string text = "# format: hosmo-tune-history/1\n# stopped by signal 2 (Interrupt) after " +
                       std::to_string(k) + " of 40 evaluations\n";
    std::size_t at = h.find('\n', header) + 1;
    text += h.substr(header, at - header);
    for (int row = 0; row <= k; ++row) {
      const std::size_t end = h.find('\n', at) + 1;
      text += h.substr(at, end - at);
      at = end;
    }
    return text;
  };
  for (const int k : {0, 12, 33, 40}) {
    const std::string stopped = path("stopped" + std::to_string(k) + ".csv");
    { std::ofstream(stopped) << stopped_after(k); }
    const RunResult r = run(t + "--out " + path("r.yaml") + " --history " + path("r.csv") +
                            " --scores " + path("r_scores.csv") + " --resume " + stopped);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(
        r.output.find("tune: resumed from " + stopped + ": " + std::to_string(k) + " of its " +
                      std::to_string(k) + " evaluations given back, not simulated again"),
        std::string::npos)
        << r.output;
    EXPECT_EQ(slurp(dir / "r.yaml"), slurp(dir / "whole.yaml")) << k;
    EXPECT_EQ(slurp(dir / "r.csv"), h) << k;
    EXPECT_EQ(slurp(dir / "r_scores.csv"), slurp(dir / "whole_scores.csv")) << k;
  }
  // A history of another tune: exit 2, the file's line and column, nothing written.
  const std::string s33 = path("stopped33.csv");
  const auto refused = [&](const std::string& args, const std::string& said) {
    fs::remove(dir / "no.yaml");
    const RunResult r = run(args + " --out " + path("no.yaml") + " --resume " + s33);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(said), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "no.yaml")) << args;
  };
  // (Row 3, the search's first random point, is on line 4 + 3.)
  refused(t + "--seed 2", s33 + ":7: field 'ln_alpha1': evaluation 3 of this tune is at ");
  refused(t + "--margin 1.5", s33 + ":4: field 'objective': row 0 (the rule-based start) has J ");
  refused(t + "--observer sub_optimal", s33 + ":3: the history's decision variables (ln_alpha1,");
  refused(base + "--max-evals 0", "--resume gives back a search's evaluations, and --max-evals 0");
  // An input is never overwritten.
  refused(t + "--history " + s33,
          s33 + ": field '--history': would overwrite the input file '" + s33 + "'");
  EXPECT_EQ(slurp(s33), stopped_after(33));
  // Checkpoints go to regular files only: to standard output the history is
  // written once, at the end (a checkpoint every 1 ms would repeat it).
  {
    const RunResult r = run(base + "--max-evals 200 -q --out " + path("cp.yaml") +
                            " --history - --checkpoint 0.001");
    ASSERT_EQ(r.code, 0) << r.output;
    std::size_t formats = 0;
    for (std::size_t at = r.output.find("# format: hosmo-tune-history/1"); at != std::string::npos;
         at = r.output.find("# format: hosmo-tune-history/1", at + 1))
      ++formats;
    EXPECT_EQ(formats, 1u);
    EXPECT_EQ(r.output.find("# checkpoint"), std::string::npos);
    EXPECT_NE(r.output.find("\n200,"), std::string::npos);
  }
  // Without --history no checkpoint is written: not to '' (a warning) nor,
  // with several kinds, to '.threshold', '.adaptive', ... in the working
  // folder, where they once went.  An explicit --checkpoint without it, which
  // would leave a killed tune nothing to resume from, is refused.
  {
    const fs::path cwd = dir / "cwd";
    fs::create_directories(cwd);
    fs::create_directories(dir / "nohist");
    const auto run_in_cwd = [&](const std::string& options, int& status) {
      return shell_output("cd " + cwd.string() + " && " + std::string(HOSMO_BINARY) + " " + base +
                              options + " --out " + path("nohist/o.yaml") + " 2>&1",
                          status);
    };
    int status = -1;
    std::string said = run_in_cwd("--max-evals 60 --decision all --checkpoint 0.001", status);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << said;
    EXPECT_NE(said.find("tune: --checkpoint requires --history"), std::string::npos) << said;
    EXPECT_TRUE(fs::is_empty(dir / "nohist"));
    said = run_in_cwd("--max-evals 60 --decision all", status);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << said;
    EXPECT_EQ(said.find("checkpoint"), std::string::npos) << said;
    EXPECT_TRUE(fs::is_empty(cwd)) << fs::directory_iterator(cwd)->path();
    std::vector<std::string> made;
    for (const auto& e : fs::directory_iterator(dir / "nohist"))
      made.push_back(e.path().filename().string());
    std::sort(made.begin(), made.end());
    EXPECT_EQ(made, (std::vector<std::string>{"o.adaptive.yaml", "o.cusum.yaml", "o.motion.yaml",
                                              "o.threshold.yaml", "o.yaml"}));
  }
  // A history without points (an older hosmo's, or --max-evals 0), and other files.
  const std::string old = path("old.csv");
  { std::ofstream(old) << "# format: hosmo-tune-history/1\nevaluation,objective,best\n0,5,5\n"; }
  const std::string log = config("datasets/comau/paper_exp.csv");
  const std::string gap = path("gap.csv");
  {
    std::string g = stopped_after(3);
    g.replace(g.find("\n2,"), 3, "\n7,");
    std::ofstream(gap) << g;
  }
  for (const auto& [file, said] : std::vector<std::pair<std::string, std::string>>{
           {old, old + ":2: the history has no decision-variable columns"},
           {log, log + ":1: not a tune --history file"},
           {gap, gap + ":6: field 'evaluation': row 2 is evaluation 7"}}) {
    const RunResult r = run(t + "--out " + path("no.yaml") + " --resume " + file);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(said), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "no.yaml"));
  }
  fs::remove_all(dir);
}

/// The number after `"key": ` in `json` from `from` on (NaN if absent).
double json_number_after(const std::string& json, const std::string& from, const std::string& key) {
  const auto a = json.find(from);
  if (a == std::string::npos) return std::nan("");
  const auto k = json.find("\"" + key + "\": ", a);
  return k == std::string::npos ? std::nan("") : std::stod(json.substr(k + key.size() + 4));
}

// tune --also-local writes the config of lowest hold-out J among the start,
// the default search's optimum and the local search's from the start; the
// last is the optimum of a tune with --global none, byte for byte.
TEST(Cli, TuneAlsoLocalWritesTheBestOnTheHoldOutOfBothSearches) {
  const fs::path dir = hosmo::test::scratch_dir("cli_tune_also_local");
  const std::string model = (dir / "model.yaml").string();
  ASSERT_EQ(run("identify --quiet --robot " + config("configs/robots/comau_smart3.yaml") +
                " --out " + model + " " + config("datasets/comau/excitation.csv"))
                .code,
            0);
  const std::string set =
      " --model " + model + " --scenarios " + config("tests/data/tuning_small.yaml");
  const std::string common = "tune --quiet" + set + " --max-evals 40";
  const RunResult both =
      run(common + " --also-local --json --out " + (dir / "both.yaml").string() + " --scores " +
          (dir / "s.csv").string() + " --history " + (dir / "both_h.csv").string());
  ASSERT_EQ(both.code, 0) << both.output;
  const RunResult plain = run(common + " --json --out " + (dir / "plain.yaml").string());
  ASSERT_EQ(plain.code, 0) << plain.output;
  const RunResult local =
      run(common + " --global none --json --out " + (dir / "local.yaml").string());
  ASSERT_EQ(local.code, 0) << local.output;
  // The hold-out scores (the summary's "holdout" object, after "tuning").
  auto holdout = [](const RunResult& r, const std::string& which) {
    const auto at = r.output.find("\"holdout\": {");
    return at == std::string::npos
               ? std::nan("")
               : json_number_after(r.output.substr(at), "\"" + which + "\": {", "objective");
  };
  const double start = holdout(both, "start"), optimum = holdout(both, "optimum"),
               local_j = holdout(both, "local");
  // They are the plain tune's and the --global none tune's scores.
  EXPECT_EQ(start, holdout(plain, "start"));
  EXPECT_EQ(optimum, holdout(plain, "optimum"));
  EXPECT_EQ(local_j, holdout(local, "optimum"));
  ASSERT_FALSE(std::isnan(start) || std::isnan(optimum) || std::isnan(local_j)) << both.output;
  // Which search wins depends on the last bits (an AVX2 build's are others).
  if (const std::string why = hosmo::test::other_numerics(binary_numerics()); !why.empty())
    GTEST_SKIP() << why;
  // On this set the local search generalises best: it is what is written.
  ASSERT_LT(local_j, std::min(start, optimum)) << both.output;
  EXPECT_NE(both.output.find("\"chosen\": \"local\""), std::string::npos) << both.output;
  EXPECT_EQ(observer_section(dir / "both.yaml"), observer_section(dir / "local.yaml"));
  EXPECT_NE(observer_section(dir / "both.yaml"), observer_section(dir / "plain.yaml"));
  const std::string file = slurp(dir / "both.yaml");
  EXPECT_NE(file.find("chosen: local"), std::string::npos);
  EXPECT_NE(file.find("local_holdout:"), std::string::npos);
  EXPECT_NE(file.find("; LN_SBPLX from the start (39)"), std::string::npos);
  EXPECT_EQ(slurp(dir / "plain.yaml").find("local_holdout:"), std::string::npos);
  EXPECT_NE(slurp(dir / "s.csv").find("\nholdout,local,"), std::string::npos);
  // A plain tune resumed from that history gives back the 40 rows of the
  // default search, writes the plain tune's config, and says that the local
  // search's 39 rows are not used.
  const RunResult resumed =
      run("tune --max-evals 40" + set + " --resume " + (dir / "both_h.csv").string() + " --out " +
          (dir / "resumed.yaml").string());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find(": 40 of its 79 evaluations given back, not simulated again; the "
                                "other 39 are past this tune's 40 evaluations and not used (was "
                                "it run with a larger --max-evals or with --also-local?)\n"),
            std::string::npos)
      << resumed.output;
  EXPECT_EQ(observer_section(dir / "resumed.yaml"), observer_section(dir / "plain.yaml"));
  // Said on stderr, with the three hold-out scores.
  const RunResult said =
      run("tune --max-evals 40 --also-local" + set + " --out " + (dir / "said.yaml").string());
  EXPECT_NE(said.output.find("tune: the local search's optimum is kept: it scored below the "
                             "optimum and the start on the hold-out runs (J "),
            std::string::npos)
      << said.output;
  // With the nine-parameter model both optima overfit this small set (as in
  // the next test): the start is kept, and said so.
  const std::string nine = (dir / "nine.yaml").string();
  ASSERT_NO_FATAL_FAILURE(identify_nine_parameter_model(nine));
  const RunResult kept =
      run("tune --max-evals 40 --also-local --model " + nine + " --scenarios " +
          config("tests/data/tuning_small.yaml") + " --out " + (dir / "kept.yaml").string());
  ASSERT_EQ(kept.code, 0) << kept.output;
  EXPECT_NE(kept.output.find("tune: the start is kept: neither optimum scored below it on the "
                             "hold-out runs (J "),
            std::string::npos)
      << kept.output;
  EXPECT_NE(slurp(dir / "kept.yaml").find("chosen: start"), std::string::npos);
  // Without a global phase or a search it has nothing to do: refused before
  // any simulation, nothing written.
  for (const std::string bad :
       {" --max-evals 40 --global none", " --max-evals 40 --local none", " --max-evals 0"}) {
    const RunResult r =
        run("tune --quiet --also-local" + set + bad + " --out " + (dir / "no.yaml").string());
    EXPECT_EQ(r.code, 2) << bad << r.output;
    EXPECT_NE(r.output.find("--also-local runs the local algorithm alone"), std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "no.yaml")) << bad;
  }
  fs::remove_all(dir);
}

TEST(Cli, TuneIsDeterministicAndItsStartIsWhatExportWrites) {
  const fs::path dir = hosmo::test::scratch_dir("cli_tune");
  // The paper's nine-parameter model (--extras none): on this small set its
  // 40-evaluation optimum overfits the tuning runs, which exercises the
  // start being kept (with the Coulomb model that auto chooses, it does not).
  const std::string model = (dir / "model.yaml").string();
  ASSERT_NO_FATAL_FAILURE(identify_nine_parameter_model(model));
  const std::string set = " --scenarios " + config("tests/data/tuning_small.yaml");
  const std::string common = "tune --quiet --model " + model + set;
  const RunResult one =
      run(common + " --max-evals 40 --threads 1 --out " + (dir / "t1.yaml").string());
  ASSERT_EQ(one.code, 0) << one.output;
  const RunResult two = run(common + " --max-evals 40 --threads 2 --out " +
                            (dir / "t2.yaml").string() + " --json --history " +
                            (dir / "h.csv").string() + " --scores " + (dir / "s.csv").string());
  ASSERT_EQ(two.code, 0) << two.output;
  // The same file, byte for byte, whatever the thread count.
  EXPECT_EQ(slurp(dir / "t1.yaml"), slurp(dir / "t2.yaml"));
  EXPECT_NE(two.output.find("\"holdout\": {\"start\""), std::string::npos);
  EXPECT_NE(slurp(dir / "t2.yaml").find("optimum_holdout:"), std::string::npos);
  // The history starts at the start: row 0 is the summary's starting J.
  EXPECT_NE(slurp(dir / "h.csv").find("# format: hosmo-tune-history/1\n"), std::string::npos);
  EXPECT_NE(slurp(dir / "h.csv").find("evaluation,objective,best,ln_alpha1,"), std::string::npos);
  EXPECT_NE(slurp(dir / "h.csv").find(",p,debounce\n0,"), std::string::npos);
  EXPECT_NE(slurp(dir / "h.csv").find("\n1,"), std::string::npos);
  EXPECT_EQ(slurp(dir / "s.csv").rfind("# format: hosmo-tune-scores/1\n", 0), 0u);
  EXPECT_NE(slurp(dir / "s.csv").find("holdout,optimum,holdout/s9/ramp/j3,3,"), std::string::npos);
  // On this small set 40 evaluations overfit the tuning runs: the optimum
  // scores worse than the start on the hold-out runs, so the start is what
  // is written (and said), never the worse config.
  EXPECT_NE(two.output.find("\"chosen\": \"start\""), std::string::npos) << two.output;
  EXPECT_NE(slurp(dir / "t2.yaml").find("chosen: start"), std::string::npos);
  const RunResult rule = run(common + " --max-evals 0 --out " + (dir / "t0.yaml").string());
  ASSERT_EQ(rule.code, 0) << rule.output;
  EXPECT_EQ(observer_section(dir / "t2.yaml"), observer_section(dir / "t0.yaml"));
  const RunResult said =
      run("tune --model " + model + set + " --max-evals 40 --out " + (dir / "t3.yaml").string());
  EXPECT_NE(said.output.find("tune: the start is kept: the optimum scored worse than it on the "
                             "hold-out runs (J "),
            std::string::npos)
      << said.output;
  // Its stderr is a pipe here, not a terminal: the progress still starts
  // with the simulation line (it used to be written on a terminal alone).
  EXPECT_NE(said.output.find("tune: simulating 7 tuning and 7 hold-out runs on 1 rank(s)"),
            std::string::npos)
      << said.output;

  // --max-evals 0 writes the rule-based start: export on the same fault-free
  // runs plus the same measured log writes the same observer, for every kind.
  for (const std::string kind : {"super_twisting", "sub_optimal", "momentum"}) {
    const fs::path logs = dir / ("logs_" + kind);
    const std::string measured = " " + config("datasets/comau/excitation_exact.csv");
    ASSERT_EQ(run(common + " --observer " + kind + " --max-evals 0 --out " +
                  (dir / "start.yaml").string() + " --write-logs " + logs.string() +
                  " --calibrate" + measured)
                  .code,
              0);
    ASSERT_TRUE(fs::exists(logs / "tuning_s1_fault_free1.csv"));
    ASSERT_EQ(run("export --model " + model + " --observer " + kind + " --out " +
                  (dir / "export.yaml").string() + " --calibrate" + measured + " " +
                  (logs / "tuning_s1_fault_free1.csv").string())
                  .code,
              0);
    EXPECT_FALSE(observer_section(dir / "start.yaml").empty());
    EXPECT_EQ(observer_section(dir / "start.yaml"), observer_section(dir / "export.yaml")) << kind;
    // The exact-plant log differs from the identified model more than the
    // simulated runs do, so its peak sets thresholds that miss every event:
    // the mean delay over no detected event is written as null (it used to
    // be a NaN that failed the write).
    if (kind == "super_twisting") {
      EXPECT_NE(slurp(dir / "start.yaml").find("mean_delay_s: ~"), std::string::npos);
    }
    if (kind == "super_twisting") {
      EXPECT_NE(observer_section(dir / "start.yaml"), observer_section(dir / "t1.yaml"));
    }
  }

  // Bad input: exit 2, a message that names the rule, no output file.
  auto bad = [&](const std::string& text, const std::string& extra,
                 const std::string& expect) -> RunResult {
    const fs::path f = dir / "bad_set.yaml";
    std::string s = text;
    std::ofstream(f) << s;
    const fs::path out = dir / "bad_out.yaml";
    const RunResult r = run("tune --quiet --model " + model + " --scenarios " + f.string() +
                            " --out " + out.string() + " " + extra);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << expect;
    return r;
  };
  std::string small = slurp(config("tests/data/tuning_small.yaml"));
  const std::string scen = config("tests/data/tune_short.yaml");
  for (std::size_t at; (at = small.find("scenario: tune_short.yaml")) != std::string::npos;)
    small.replace(at, 25, "scenario: " + scen);
  auto edit = [&](std::string from, std::string to) {
    std::string s = small;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  bad(edit("{kind: abrupt,", "{kind: abrupt, joints: [2, 5],"), "", "joint 5 does not exist");
  bad(small + "bounds: {p: [0.05, 0.01]}\n", "", "above the upper bound");
  // A gain_scale whose upper end puts alpha below the noise's acceleration
  // (it said "tuning bound of alpha1: lower 0.028 is above upper 0.0135"):
  // the message gives the least upper bound for every joint, and that works.
  {
    const std::string low = small + "bounds: {gain_scale: [0.001, 0.002]}\n";
    const RunResult r =
        bad(low, "--max-evals 5",
            "the tuning set's bounds.gain_scale: its upper bound 0.002 puts joint ");
    const std::string key = "give an upper bound of at least ";
    const auto at = r.output.find(key);
    ASSERT_NE(at, std::string::npos) << r.output;
    const std::string least =
        r.output.substr(at + key.size(), r.output.find(' ', at + key.size()) - at - key.size());
    std::string fixed = low;
    fixed.replace(fixed.find("0.002]"), 5, least);
    std::ofstream(dir / "fixed_set.yaml") << fixed;
    const RunResult ok = run("tune --quiet --max-evals 5 --model " + model + " --out " +
                             (dir / "fixed_out.yaml").string() + " --scenarios " +
                             (dir / "fixed_set.yaml").string());
    EXPECT_EQ(ok.code, 0) << least << ": " << ok.output;
  }
  bad(small + "scoring: {settle: -0.1}\n", "", "field 'scoring.settle': must be non-negative (s)");
  bad(edit("onsets: [1.3, 1.6], fault_free: 1", "onsets: [1.3, 1.6], fault_free: 0"),
      "--max-evals 0", "no fault-free run");
  {  // a model of another robot: the same file with other link lengths
    std::string m = slurp(model);
    m.replace(m.find("lengths: [0.65, 0.6576, 0.34]"), 29, "lengths: [0.5, 0.5, 0.3]");
    std::ofstream(dir / "other_model.yaml") << m;
    const RunResult r = run("tune --quiet --model " + (dir / "other_model.yaml").string() + set +
                            " --out " + (dir / "other_out.yaml").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("identified for another robot"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "other_out.yaml"));
  }
  fs::remove_all(dir);
}

/// Line (1-based) of the first line of `text` that starts with `start`.
long line_of(const std::string& text, const std::string& start) {
  long line = 1;
  for (std::size_t p = 0; p < text.size();) {
    if (text.compare(p, start.size(), start) == 0) return line;
    const std::size_t e = text.find('\n', p);
    if (e == std::string::npos) break;
    p = e + 1;
    ++line;
  }
  ADD_FAILURE() << "no line starts with '" << start << "'";
  return 0;
}

/// A model file whose covariance has C(1,2) != C(2,1).
std::string asymmetric(std::string m) {
  const auto at = m.find("covariance:");
  const auto row = m.find("- [", at);
  const auto comma = m.find(',', row);
  const auto next = m.find(',', comma + 1);
  m.replace(comma + 1, next - comma - 1, " 0.5");
  return m;
}

/// A model file whose covariance is symmetric with a negative eigenvalue:
/// C(1,2) = C(2,1) = 10 √(C11 C22).
std::string indefinite(std::string m) {
  const auto at = m.find("covariance:");
  const auto r1 = m.find("- [", at);
  const auto r2 = m.find("- [", r1 + 3);
  // Second entry of row 1, first entry of row 2.
  const auto c1 = m.find(',', r1);
  const auto c1e = m.find(',', c1 + 1);
  m.replace(c1 + 1, c1e - c1 - 1, " 1.0");
  const auto r2b = m.find("- [", r1 + 3);
  (void)r2;
  const auto c2e = m.find(',', r2b);
  m.replace(r2b + 3, c2e - r2b - 3, "1.0");
  return m;
}

/// A second `observer:` block appended (a duplicate top-level key).
std::string observer_block(const std::string& text) {
  const auto a = text.find("\nobserver:"), b = text.find("\nprovenance:");
  return text.substr(a + 1, b - a);
}

/// Every file under `dir` (recursively) with its bytes; other types by name only.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file())
      m[e.path().string()] = slurp(e.path());
    else
      m[e.path().string()] = e.is_directory() ? "<dir>" : "<special>";
  }
  return m;
}

std::map<std::string, std::string> snapshot_files(const std::vector<std::string>& files) {
  std::map<std::string, std::string> m;
  for (const auto& f : files) m[f] = slurp(f);
  return m;
}

/// Bad input across every verb, as a table: each row's files are written,
/// the command must exit 2, print the expected message (file, field or rule)
/// and leave no output file.
// An integer option is read in decimal: CLI11's own conversion read "010"
// as octal 8 (identify --order 010 wrote filter_order: 8).
TEST(Cli, IntegerOptionsAreDecimal) {
  const fs::path dir = hosmo::test::scratch_dir("cli_decimal");
  const std::string scenario = config("configs/scenarios/paper_exp.yaml");
  for (const std::string seed : {"010", "+10", "10"}) {
    const RunResult r = run("simulate --quiet --seed " + seed + " --out " +
                            (dir / ("s" + seed + ".csv")).string() + " " + scenario);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(slurp(dir / ("s" + seed + ".csv")).find("# seed: 10\n"), std::string::npos) << seed;
  }
  EXPECT_EQ(slurp(dir / "s010.csv"), slurp(dir / "s10.csv"));
  const std::string model = (dir / "m.yaml").string();
  ASSERT_EQ(run("identify --quiet --extras none --order 010 --robot " +
                config("configs/robots/comau_smart3.yaml") + " --out " + model + " " +
                config("datasets/comau/excitation.csv"))
                .code,
            0);
  EXPECT_NE(slurp(model).find("filter_order: 10\n"), std::string::npos) << slurp(model);
  fs::remove_all(dir);
}

TEST(Cli, BadInputTableEveryVerb) {
  const fs::path dir = hosmo::test::scratch_dir("cli_bad_table");
  auto file = [&](const std::string& name, const std::string& text) {
    fs::create_directories((dir / name).parent_path());
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  auto with_file = [&](const std::string& name, const std::string& text) {
    file(name, text);
    return std::string();  // made for a case's setup; adds nothing to its command
  };
  const std::string robots = config("configs/robots/");
  const std::string comau = robots + "comau_smart3.yaml";
  const std::string good_log = config("datasets/comau/paper_exp.csv");
  const std::string model = (dir / "model.yaml").string();
  ASSERT_EQ(run("identify --quiet --robot " + comau + " --out " + model + " " +
                config("datasets/comau/excitation.csv"))
                .code,
            0);
  const std::string observer = (dir / "observer.yaml").string();
  ASSERT_EQ(run("export --quiet --model " + model + " --out " + observer).code, 0);
  const std::string observer_text = slurp(observer);
  const std::string diag = (dir / "diag.csv").string();
  ASSERT_EQ(run("observe --quiet --config " + observer + " --out " + diag + " " + good_log).code,
            0);
  std::string scenario = slurp(config("configs/scenarios/paper_exp.yaml"));
  scenario.replace(scenario.find("../robots/"), 10, robots);
  auto edited = [](std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    if (at == std::string::npos)
      ADD_FAILURE() << "no '" << from << "'";
    else
      s.replace(at, from.size(), to);
    return s;
  };
  const std::string header = "t,q1,q2,q3,tau1,tau2,tau3\n";
  std::string rows, rows_2ms, still;
  for (int k = 0; k < 40; ++k) rows += std::to_string(0.001 * k) + ",0.1,0.2,0.3,1,2,3\n";
  for (int k = 0; k < 40; ++k) rows_2ms += std::to_string(0.002 * k) + ",0.1,0.2,0.3,1,2,3\n";
  for (int k = 0; k < 3000; ++k) still += std::to_string(0.001 * k) + ",0.1,0.2,0.3,500,100,10\n";
  fs::create_directories(dir / "adir");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);

  // A campaign.csv of one ok item whose hold-out J is `j`.
  const auto campaign_table = [](const std::string& j) {
    return "# format: hosmo-campaign-table/1\n"
           "item,model,observer,decision,tuning_set,seed,status,chosen,evaluations,"
           "holdout_objective,violations,false_alarms,missed,not_isolated,diverged,mean_delay_ms,"
           "max_delay_ms,mean_nrmse,start_objective,error\n"
           "000-m-super_twisting-threshold-s-s1,m.yaml,super_twisting,threshold,s.yaml,1,ok,"
           "optimum,20," +
           j + ",0,0,0,0,0,35,72,0.028,3554,\n";
  };
  struct Case {
    std::string command;  // "OUT" is replaced by the output path
    std::string expect;
  };
  const std::vector<Case> cases = {
      // simulate
      {"simulate --out OUT " + file("s_joint.yaml", edited(scenario, "joint: 3,", "joint: 4,")),
       "joint 4 does not exist"},
      {"simulate --out OUT " + file("s_key.yaml", edited(scenario, "duration: 13", "duraton: 13")),
       "field 'duration': required key is missing"},
      {"simulate --out OUT " +
           file("s_bad.yaml", edited(scenario, "kp: [400, 400, 400]", "kp: [400, 400]")),
       "controller.kp"},
      // identify
      {"identify --robot " + comau + " --out OUT " +
           file("l_nan.csv", header + rows + "0.04,nan,0.2,0.3,1,2,3\n"),
       "l_nan.csv:42"},
      {"identify --robot " + comau + " --out OUT " +
           file("l_time.csv", header + rows + "0.01,0.1,0.2,0.3,1,2,3\n"),
       "l_time.csv:42"},
      {"identify --robot " + comau + " --out OUT " +
           file("l_col.csv", "t,q1,q2,q3,tau1,tau2\n0,0,0,0,0,0\n"),
       "tau3"},
      {"identify --robot " + file("r_key.yaml", edited(slurp(comau), "gravity:", "gravty:")) +
           " --out OUT " + good_log,
       "gravty"},
      // predict, export, tune: a model that is not one
      {"predict --model " +
           file("m_fmt.yaml", edited(slurp(model), "hosmo-model/1", "hosmo-model/9")) +
           " --out OUT " + good_log,
       "hosmo-model/1"},
      {"export --model " + (dir / "m_fmt.yaml").string() + " --out OUT", "hosmo-model/1"},
      {"tune --model " + (dir / "m_fmt.yaml").string() + " --out OUT --scenarios " +
           config("tests/data/tuning_small.yaml"),
       "hosmo-model/1"},
      // observe: a config with a negative gain, a log with a missing column
      {"observe --out OUT --config " +
           file("o_gain.yaml", edited(observer_text, "alpha: [", "alpha: [-")) + " " + good_log,
       "alpha"},
      {"observe --out OUT --config " + observer + " " + (dir / "l_col.csv").string(), "tau3"},
      // evaluate: not a diagnosis file
      {"evaluate --diag " + good_log + " --truth " + good_log, "not a diagnosis file"},
      // report: one truth log per diagnosis
      {"report --out OUT --diag " + good_log, "one truth log per --diag"},
      // excite: a range that does not fit the robot
      {"excite --robot " + comau + " --out OUT --range 1 1", "--range"},

      // --- outputs that would harm what is there (issue: no input is ever harmed)
      // an output inside a folder the run writes, holding one of its inputs
      {"report --out " + (dir / "rep").string() + " --diag " + file("rep/index.html", "x") +
           " --truth " + good_log,
       "lies inside this output folder"},
      {"report --out " + (dir / "rep").string() + " --model " + file("rep/data/m.yaml", "x"),
       "lies inside this output folder"},
      // a folder with a data/ (or index.html, fig/) of its own is not
      // replaced by a report (report deleted the user's data/ folder)
      {"report --out " + (dir / "own").string() + " --model " + model +
           with_file("own/data/notes.txt", "mine"),
       "own: field '--out': holds 'data', which the report would replace, and is not a previous "
       "hosmo report"},
      {"report --out " + (dir / "own2").string() + " --model " + model +
           with_file("own2/index.html", "<html><title>my site</title>") +
           with_file("own2/fig/a.png", "png"),
       "holds 'index.html', 'fig', which the report"},
      {"tune --model " + model + " --out OUT --scenarios " +
           config("tests/data/tuning_small.yaml") + " --write-logs " + (dir / "wl").string() +
           " --calibrate " + file("wl/tuning_s1_fault_free1.csv", header + rows),
       "lies inside this output folder"},
      // every output is checked before the first is written
      {"tune --max-evals 0 --model " + model + " --out OUT --scenarios " +
           config("tests/data/tuning_small.yaml") + " --history " +
           (dir / "missing/h.csv").string(),
       "output folder '" + (dir / "missing").string() + "' does not exist"},
      {"tune --max-evals 0 --model " + model + " --out OUT --scenarios " +
           config("tests/data/tuning_small.yaml") + " --scores " + (dir / "missing/s.csv").string(),
       "does not exist"},
      // an output inside a "folder" that is a file (it said "does not exist")
      {"observe --config " + observer + " --out " + good_log + "/d.csv " + good_log,
       "output folder '" + good_log + "' is a file, not a folder"},
      // a FIFO given as a log is refused before open() (which would block)
      {"observe --out OUT --config " + observer + " " + (dir / "fifo").string(), "is a FIFO"},
      {"report --out '' --model " + model,
       "--out: the output folder is empty (an unset shell variable?): give a folder name"},
      {"simulate --out '' " + config("configs/scenarios/paper_exp.yaml"),
       "--out: the output path is empty (an unset shell variable?): give a file name, or '-'"},
      // an empty optional output or input (an unset variable) is refused: an
      // empty --history or --scores wrote nothing, in silence
      {"tune --max-evals 0 --model " + model + " --out OUT --scenarios " +
           config("tests/data/tuning_small.yaml") + " --history ''",
       "tune: --history: the path is empty (an unset shell variable?)"},
      {"tune --max-evals 0 --model " + model + " --out OUT --scenarios " +
           config("tests/data/tuning_small.yaml") + " --scores ''",
       "tune: --scores: the path is empty"},
      {"identify --robot " + comau + " --out OUT --extras '' " + good_log,
       "--extras: '' names no extra (an unset shell variable?): give auto (the default), none, "
       "or a list"},
      {"observe --config '' --out OUT " + good_log,
       "missing:\n  '' (an empty path: an unset shell variable?): give a file"},
      {"report --out " + file("afile.txt", "x") + " --model " + model, "must be a folder"},
      {"observe --config " + observer + " --out " + observer + " " + good_log,
       "would overwrite the input"},
      {"observe --config " + observer + " --out " +
           (dir / "." / ".." / dir.filename() / "observer.yaml").string() + " " + good_log,
       "would overwrite the input"},

      // --- numbers
      {"observe --out OUT --config " + observer + " " +
           file("l_big.csv", header + rows + "0.04,1e999,0.2,0.3,1,2,3\n"),
       "l_big.csv:42: field 'q1': '1e999' is out of range"},
      {"identify --robot " + comau + " --out OUT " +
           file("l_nbig.csv", header + rows + "0.04,0.1,0.2,0.3,-1e999,2,3\n"),
       "l_nbig.csv:42: field 'tau1': '-1e999' is out of range"},
      {"observe --out OUT --config " + observer + " " +
           file("l_huge.csv", header + rows + "0.04,0.1,0.2,0.3,1e308,2,3\n"),
       "l_huge.csv:42: field 'tau1'"},
      {"predict --model " + model + " --out OUT " + (dir / "l_huge.csv").string(),
       "100 × the joint's torque limit"},
      // options that act only with another were ignored alone
      {"predict --model " + model + " --skip-periods 3 --out OUT " + good_log,
       "predict: --skip-periods requires --period"},
      {"identify --robot " + comau + " --prior-weight 5 --out OUT " + good_log,
       "identify: --prior-weight weighs the prior of --prior or --physical"},
      {"identify --robot " + comau + " --position-noise 1e-6 --out OUT -- " + good_log,
       "identify: --position-noise is the noise of --method eiv (the method is ml)"},
      {"identify --robot " + comau + " --method eiv --position-noise 1e-6 --out OUT -- " + good_log,
       "--extras auto (the default) needs --method ml, wls or ols (the selection refits every "
       "candidate); with eiv give --extras none or a list such as coulomb"},
      {"identify --robot " + comau + " --seed 3 --out OUT " + good_log,
       "identify: --seed requires --monte-carlo"},
      {"identify --robot " + comau + " --scenario " + config("configs/scenarios/paper_exp.yaml") +
           " --out OUT " + good_log,
       "identify: --scenario requires --monte-carlo"},
      {"export --model " + model + " --observer momentum --discretization explicit --out OUT",
       "export: --discretization is the Super-Twisting observer's (the observer is momentum)"},
      {"tune --model " + model + " --observer sub_optimal --discretization implicit --out OUT",
       "tune: --discretization is the Super-Twisting observer's (the observer is sub_optimal)"},
      {"export --model " + model + " --margin 3 --out OUT",
       "export: --margin requires --calibrate"},
      {"export --model " + model + " --warmup 2 --out OUT",
       "export: --warmup requires --calibrate"},
      {"observe --config " + observer + " --on-nonfinite skip --out OUT " + good_log,
       "observe: --on-nonfinite acts on a stream ('-'): a log file with a non-finite sample is "
       "refused, with its line; to skip such samples, stream the file: hosmo observe --config "
       "CONFIG --on-nonfinite skip --out OUT - < " +
           good_log},
      {"simulate --out OUT " + file("s_noise.yaml", edited(scenario, "torque_noise_variance: 1.0",
                                                           "torque_noise_variance: 1e300")),
       "torque_noise_variance"},
      {"simulate --out OUT " +
           file("s_mag.yaml", edited(scenario, "magnitude: -50.0", "magnitude: -1e300")),
       "faults[0].magnitude"},
      {"simulate --out OUT " + file("s_q0.yaml", edited(scenario, "q0: [0.3", "q0: [1e300")),
       "trajectory.q0"},
      {"simulate --out OUT " +
           file("s_long.yaml", edited(scenario, "duration: 13", "duration: 1e9")),
       "GiB of memory"},
      // --filter-stages: the observer file's rule (valid_filter_stages), in its words
      {"export --filter-stages 3 --out OUT --model " + model,
       "--filter-stages: '3' must be 1 (the paper's eq. 16) or 2"},
      {"tune --max-evals 0 --filter-stages 0 --out OUT --model " + model + " --scenarios " +
           config("tests/data/tuning_small.yaml"),
       "--filter-stages: '0' must be 1"},
      {"export --filter-stages 2.0 --out OUT --model " + model, "'2.0' must be 1"},
      // real-valued options: NaN, inf, 1e999, a sign or a fraction where the rule forbids it
      // (CLI11's Range, PositiveNumber and NonNegativeNumber let NaN through)
      {"export --margin nan --out OUT --model " + model, "--margin: 'nan' is not a finite number"},
      {"tune --max-evals 0 --global-share nan --out OUT --model " + model + " --scenarios " +
           config("tests/data/tuning_small.yaml"),
       "--global-share: 'nan' is not a finite number"},
      // tune's objective has no gradient, and a bad local algorithm is
      // refused before the global phase (it used to fail only after it)
      {"tune --max-evals 40 --local LD_LBFGS --out OUT --model " + model + " --scenarios " +
           config("tests/data/tuning_small.yaml"),
       "'LD_LBFGS' needs gradients"},
      {"tune --max-evals 40 --global GD_STOGO --out OUT --model " + model + " --scenarios " +
           config("tests/data/tuning_small.yaml"),
       "'GD_STOGO' needs gradients"},
      {"tune --max-evals 40 --global AUGLAG --out OUT --model " + model + " --scenarios " +
           config("tests/data/tuning_small.yaml"),
       "'AUGLAG' needs a subsidiary optimizer"},
      {"tune --max-evals 40 --local LN_FOO --out OUT --model " + model + " --scenarios " +
           config("tests/data/tuning_small.yaml"),
       "--local: unknown NLopt algorithm 'LN_FOO'"},
      {"excite --robot " + comau + " --range 1 nan 1 --out OUT",
       "--range: 'nan' is not a finite number"},
      {"excite --robot " + comau + " --q0 0 inf 0 --out OUT", "--q0: 'inf' is not a finite number"},
      {"excite --robot " + comau + " --velocity-limit 1 0 1 --out OUT",
       "--velocity-limit: '0' must be > 0"},
      {"excite --robot " + comau + " --base-frequency 1e999 --out OUT",
       "--base-frequency: '1e999' is out of a double's range"},
      {"excite --robot " + comau + " --max-evals 1.5 --out OUT",
       "--max-evals: '1.5' is not a whole number"},
      {"excite --robot " + comau + " --harmonics 1 --out OUT",
       "--harmonics: '1' is outside [2, 20]"},
      {"excite --robot " + comau + " --max-evals 0x10 --out OUT",
       "--max-evals: '0x10' is not a whole number"},
      {"excite --robot " + comau + " --max-evals +-10 --out OUT",
       "--max-evals: '+-10' is not a whole number"},
      {"excite --robot " + comau + " --base-frequency +-1 --out OUT",
       "--base-frequency: '+-1' is not a number"},
      // a period past 10^4 s (the positions a/(l·ω) overflow: NaN), or
      // harmonics past the Nyquist frequency of the robot's 1 kHz
      {"excite --robot " + comau + " --base-frequency 1e-300 --out OUT",
       "--base-frequency 1e-300 Hz must be at least 1e-4 Hz"},
      {"excite --robot " + comau + " --base-frequency 101 --out OUT",
       "its 5 harmonics at most the Nyquist frequency 500 Hz"},
      // one log twice would count its samples twice (a covariance too small)
      {"identify --robot " + comau + " --out OUT " + good_log + " " + good_log,
       "given twice (also as '" + good_log + "'): each log counts once in the fit"},
      // a prior weight past the solver's reach (Ceres failed past 1e50)
      {"identify --robot " + comau + " --prior --prior-weight 1e50 --out OUT " + good_log,
       "--prior-weight: '1e50' is outside [1e-12, 1e+12]"},
      // an int option past its range; 10^9 periods skipped of the 13 s log's
      // one (the product skip · period was once a long's overflow)
      // a real option past its range, its bounds as written (CLI11's own
      // check printed them as "0.000000 to 1.000000")
      {"tune --global-share 1.5 --model " + good_log + " --out OUT",
       "--global-share: '1.5' is outside [0, 1]"},
      {"campaign --checkpoint -1 --out OUT " + good_log,
       "--checkpoint: '-1' is outside [0, 1e+06]"},
      {"identify --robot " + comau + " --decimate 9999999999 --out OUT " + good_log,
       "--decimate: '9999999999' is outside [1, 1000000000]"},
      {"identify --robot " + comau + " --period 10 --skip-periods 1000000000 --out OUT " + good_log,
       "needs at least 2 whole periods of 10 s after skipping 1000000000; the log has 1 (13.001 "
       "s)"},
      {"identify --robot " + comau + " --position-noise -1 -1 -1 --out OUT " + good_log,
       "--position-noise: '-1' must be >= 0"},
      // a seed is >= 0 for every verb (excite and identify took -3 and wrote it)
      {"identify --robot " + comau + " --monte-carlo 2 --seed -3 --out OUT " + good_log,
       "--seed: '-3' must be >= 0"},
      {"excite --robot " + comau + " --seed -3 --out OUT", "--seed: '-3' must be >= 0"},
      // --extras as identify reads it: '' (an unset variable) is no list
      {"excite --robot " + comau + " --extras '' --out OUT",
       "--extras: '' names no extra (an unset shell variable?): give none (the default)"},
      {"excite --robot " + comau + " --extras none,coulomb --out OUT",
       "--extras: 'none' stands alone"},
      // excite within a spatial arm's joint limits: a centre outside them
      // was reported as a reversed interval ("over [14.49, 3.51] rad")
      {"excite --robot " + config("configs/robots/franka_panda.yaml") +
           " --q0 9 0 0 -1.5 0 1.5 0 --out OUT",
       "excite: --q0 of joint 1, 9 rad, is not inside its limits [-2.8973, 2.8973] rad"},
      {"excite --robot " + config("configs/robots/franka_panda.yaml") +
           " --q0 0 0 0 -1.5 0 1.5 0 --range 3 1 1 1 1 1 1 --out OUT",
       "excite: joint 1 would move over [-3, 3] rad, outside its limits [-2.8973, 2.8973] rad"},
      {"simulate --seed 99999999999999999999 --out OUT " +
           config("configs/scenarios/paper_exp.yaml"),
       "--seed: '99999999999999999999' is past the range of a whole number"},
      {"evaluate --settle nan --json --diag " + good_log + " --truth " + good_log,
       "--settle: 'nan' is not a finite number"},
      {"evaluate --warmup -1 --diag " + good_log + " --truth " + good_log,
       "--warmup: '-1' must be >= 0"},
      // a warm-up past a fault's onset would score the start-up alarms as its detection
      {"evaluate --warmup 3.5 --diag " + diag + " --truth " + good_log,
       "paper_exp.csv: field '--warmup': joint 1's fault at 3 s starts within the 3.5 s warm-up, "
       "whose start-up alarms would count as its detection: give a --warmup of at most 3 s"},
      // a decimation that keeps one sample: no motion to fit or predict along
      {"predict --model " + model + " --decimate 1000000000 --out OUT " + good_log,
       "paper_exp.csv: field 'decimate': --decimate 1000000000 keeps 1 of the 11799 samples "
       "left after trimming: give at most --decimate 11798"},
      {"identify --robot " + comau + " --period 10 --decimate 10000 --out OUT " +
           config("datasets/comau/excitation.csv"),
       "excitation.csv: field 'decimate': --decimate 10000 keeps 1 of the period's 10000 "
       "samples: give at most --decimate 9999"},
      // report scores as evaluate does, with the same warm-up rule
      {"report --no-plots --out OUT --warmup 3.5 --diag " + diag + " --truth " + good_log,
       "paper_exp.csv: field '--warmup': joint 1's fault at 3 s starts within the 3.5 s warm-up, "
       "whose start-up alarms would count as its detection: give a --warmup of at most 3 s"},
      {"report --no-plots --out OUT --warmup nan --diag " + diag + " --truth " + good_log,
       "--warmup: 'nan' is not a finite number"},
      // evaluate and report score sample by sample: the truth is the diagnosed log
      {"evaluate --diag " + diag + " --truth " + config("datasets/comau/excitation.csv"),
       "excitation.csv: field 't': the diagnosis (of " + good_log +
           ") has 13001 samples, this log 40001"},
      {"report --no-plots --out OUT --diag " + diag + " --truth " +
           config("datasets/comau/excitation.csv"),
       "excitation.csv: field 't': the diagnosis (of " + good_log + ") has 13001 samples"},
      // report: the same file twice was tabled and plotted twice, unsaid
      {"report --no-plots --out OUT --diag " + diag + " --truth " + good_log + " --diag " + diag +
           " --truth " + good_log,
       "--diag " + diag + " --truth " + good_log + ": the same pair as --diag " + diag +
           " --truth " + good_log + " (pairs 1 and 2): give each diagnosis once"},
      {"report --no-plots --out OUT --history " +
           file("h_twice.csv", "evaluation,objective,best\n0,5,5\n") + " --history " +
           (dir / "." / "h_twice.csv").string(),
       "h_twice.csv: given twice (as " + (dir / "h_twice.csv").string() + "): give each file once"},
      // report --campaign: a metric is a number or empty (none); NaN and
      // text were once passed to the page and its data as they stood
      {"report --no-plots --out OUT --campaign " + file("c_nan.csv", campaign_table("nan")),
       "c_nan.csv:3: field 'holdout_objective': 'nan' is not a finite number"},
      {"report --no-plots --out OUT --campaign " + file("c_text.csv", campaign_table("abc")),
       "c_text.csv:3: field 'holdout_objective': 'abc' is not a number"},
      // '-' where only a file is read: said so, not "no such file"
      {"export --model - --out OUT",
       "-: standard input is not read here (only the logs of observe, identify and predict are): "
       "give a file"},
      // standard input holds one log
      {"identify --robot " + config("configs/robots/comau_smart3.yaml") +
           " --out OUT --validate - - < " + config("datasets/comau/excitation.csv"),
       "-: field 'logs': standard input is given as more than one log; it holds one"},
      {"predict --model " + model + " --out OUT - < " + file("stdin_q1.csv", "t,q1\n0,1\n"),
       "<stdin>: field 'q2': required column is missing"},
      // report: the figures' axes (a prediction's time, a history's
      // evaluations in tune's column order) were not checked
      {"report --no-plots --out OUT --prediction " +
           file("p_t.csv", "t,tau1,tau_pred1\n0,1,1\n0.002,1,1\n0.001,1,1\n"),
       "p_t.csv:4: field 't': time is not strictly increasing (0.001 after 0.002)"},
      {"report --no-plots --out OUT --history " +
           file("h_order.csv", "objective,evaluation,best\n5,0,5\n"),
       "h_order.csv:1: field 'evaluation': the columns must be evaluation,objective,best"},
      {"report --no-plots --out OUT --history " +
           file("h_back.csv", "evaluation,objective,best\n0,5,5\n2,4,4\n1,3,3\n"),
       "h_back.csv:4: field 'evaluation': the evaluations are not increasing (1 after 2)"},
      // preprocessing: values past a long's range are compared before any cast
      {"identify --robot " + comau + " --trim 1e300 --out OUT " + good_log,
       "too short for trimming 1e+300 s at each end"},
      {"identify --robot " + comau + " --cutoff 0.2 --out OUT " + good_log,
       "(the default --trim, 3 / cut-off)"},
      {"identify --robot " + comau + " --cutoff 1e-6 --trim 0 --out OUT " + good_log,
       "field 'cutoff': filter cut-off 1e-06 Hz is below 1/(the log's 13 s)"},
      {"identify --robot " + comau + " --period 10 --cutoff 600 --out OUT " + good_log,
       "field 'cutoff': filter cut-off 600 Hz is not below Nyquist"},
      {"identify --robot " + comau + " --period 1e300 --out OUT " + good_log,
       "field 'period': needs at least 2 whole periods of 1e+300 s; the log has 0 (13"},
      // a period off the log's grid names the two nearest that are on it
      {"identify --robot " + comau + " --period 5.0005 --out OUT " + good_log,
       "period 5.0005 s is not a whole number of the log's 0.001 s samples (it is 5000.5): the "
       "nearest are 5 s (5000 samples) and 5.001 s (5001)"},
      {"identify --robot " + comau + " --period 0.005 --out OUT " + good_log,
       "period 0.005 s is 5 of the log's 0.001 s samples: a period needs at least 8 of them"},
      {"identify --robot " + comau + " --out OUT " +
           file("l_gap.csv", header + rows + "1e12,0.1,0.2,0.3,1,2,3\n"),
       "field 't': the stamps span 1e+15 median steps"},
      // --extras: a list names each extra once; auto and none stand alone
      {"identify --robot " + comau + " --extras coulomb,coulomb --out OUT " + good_log,
       "--extras: extra 'coulomb' is given twice"},
      {"identify --robot " + comau + " --extras auto,offset --out OUT " + good_log,
       "--extras: 'auto' stands alone"},
      {"export --out OUT --model " + file("m_asym.yaml", asymmetric(slurp(model))),
       "is not symmetric"},
      {"tune --out OUT --scenarios " + config("tests/data/tuning_small.yaml") + " --model " +
           file("m_indef.yaml", indefinite(slurp(model))),
       "not positive semi-definite"},
      {"export --out OUT --model " +
           file("m_negvar.yaml", edited(slurp(model), "\n  variances: [", "\n  variances: [-")),
       "is negative"},

      // --- silent mismatches
      {"observe --out OUT --config " + observer + " " + file("l_2ms.csv", header + rows_2ms),
       "l_2ms.csv:3: field 't': time step 2 ms differs from the config's sample_time 1 ms"},
      {"observe --out OUT --config " + observer + " " +
           file("l_irr.csv", header + rows + "0.0405,0.1,0.2,0.3,1,2,3\n"),
       "l_irr.csv:42: field 't': time step"},
      {"observe --out OUT --config " +
           file("o_dup.yaml", edited(observer_text, "\n  sample_time: 0.001\n",
                                     "\n  sample_time: 0.001\n  sample_time: 0.002\n")) +
           " " + good_log,
       "duplicate key (first given at line"},
      {"observe --out OUT --config " +
           file("o_dup2.yaml", observer_text + observer_block(observer_text)) + " " + good_log,
       "field 'observer': duplicate key"},
      {"identify --out OUT " + good_log + " --robot " +
           file("r_dup.yaml", edited(slurp(comau), "joints: 3\n", "joints: 3\njoints: 6\n")),
       "field 'joints': duplicate key"},
      {"observe --config " + observer + " --out OUT - < " +
           file("st_back.csv", header + rows + "0.01,0.1,0.2,0.3,1,2,3\n"),
       "<stdin>:42: field 't': time is not strictly increasing"},
      {"observe --config " + observer + " --out OUT - < " + file("st_2ms.csv", header + rows_2ms),
       "<stdin>:3: field 't': time step"},
      // a stream without line ends (a device) or with binary data
      {"observe --config " + observer + " --out OUT - < /dev/zero",
       "<stdin>:1: line longer than 1 MiB: not a CSV log"},
      {"observe --config " + observer + " --out OUT - < " +
           file("st_nul.csv", header + rows + std::string("0.04,0.1,0.2,\0,1,2,3\n", 21)),
       "<stdin>:42: binary data (a NUL byte)"},
      {"identify --robot " + comau + " --out OUT " + file("l_still.csv", header + still),
       "rank deficient"},
      // no header: an empty log, and one of comments alone (it was "the file is empty")
      {"observe --config " + observer + " --out OUT " + file("l_empty.csv", ""),
       "l_empty.csv: no header row: the file is empty"},
      // a log file read line by line keeps read_log()'s rules
      {"observe --config " + observer + " --out OUT " +
           file("l_blank.csv", header + rows + "\n0.04,0.1,0.2,0.3,1,2,3\n"),
       "l_blank.csv:42: empty line inside the data"},
      {"observe --config " + observer + " --out OUT " +
           file("l_one.csv", header + "0,0.1,0.2,0.3,1,2,3\n\n"),
       "l_one.csv: has 1 samples, at least 2 are needed"},
      {"observe --config " + observer + " --out OUT " +
           file("l_nul.csv", header + rows + std::string("0.04,0.1,0.2,\0,1,2,3\n", 21)),
       "l_nul.csv:42: binary data (a NUL byte)"},
      {"observe --config " + observer + " --out OUT " +
           file("l_wide.csv", header + std::string(std::size_t{2} << 20, '1') + "\n"),
       "l_wide.csv:2: line longer than 1 MiB"},
      {"observe --config " + observer + " --out OUT " + file("l_comments.csv", "# a\n\n# b\n"),
       "l_comments.csv: no header row: the file has 3 line(s), all of them comments ('#') or "
       "empty"},
      {"observe --config " + observer + " --out OUT - < " + (dir / "l_comments.csv").string(),
       "<stdin>: no header row: the stream ended after 3 line(s), all of them comments ('#') or "
       "empty"},
      {"observe --config " + observer + " --out OUT - < /dev/null",
       "<stdin>: no header row: the stream is empty"},

      // --- messages
      {"observe --out OUT --config " + (dir / "o_gain.yaml").string() + " " + good_log,
       "o_gain.yaml:" + std::to_string(line_of(observer_text, "  alpha: [")) +
           ": field 'observer.alpha'"},
      {"identify --out OUT " + good_log + " --robot " +
           file("r_grav.yaml", edited(slurp(comau), "gravity: 9.81", "gravity: -9.81")),
       "r_grav.yaml:" + std::to_string(line_of(slurp(comau), "gravity:")) + ": field 'gravity'"},
      {"identify --out OUT " + good_log + " --robot " + (dir / "adir").string(), "directory"},
      // every missing input at once, in hosmo's voice
      {"identify --out OUT --robot " + (dir / "no_robot.yaml").string() + " " +
           (dir / "no_log1.csv").string() + " " + (dir / "no_log2.csv").string(),
       "hosmo: error: 3 input file(s) missing:\n  " + (dir / "no_robot.yaml").string() +
           ": no such file\n  " + (dir / "no_log1.csv").string() + ": no such file\n  " +
           (dir / "no_log2.csv").string() + ": no such file"},
      {"identify --out OUT " + good_log, "hosmo: error: identify: --robot is required"},
      // the fit log after --validate A, with an option after it, is taken as
      // a second held-out log (CLI11 said only "logs is required"; at the
      // end of the line CLI11 gives the last file to the logs itself)
      {"identify --robot " + comau + " --out OUT --validate " + good_log + " " + good_log +
           " --quiet",
       "identify: logs is required: the 2 files after --validate were all taken as its values "
       "(it takes every file that follows it); give the logs before --validate, or end its list "
       "with '--'"},
      {"identfy --out OUT", "unknown verb 'identfy'; did you mean 'identify'?"},
      {"frobnicate", "unknown verb 'frobnicate'; the closest verb is"},
      // a misspelt option is named, with the closest one (CLI11 said that
      // --robot was missing, or listed it among unexpected arguments)
      {"identify --robt " + comau + " --out OUT " + good_log,
       "hosmo: error: identify: unknown option '--robt'; did you mean '--robot'?"},
      {"identify --robot " + comau + " --out OUT --extra none " + good_log,
       "hosmo: error: identify: unknown option '--extra'; did you mean '--extras'?"},
      {"identify --robot " + comau + " --out OUT --zzzzzzzz " + good_log,
       "hosmo: error: identify: unknown option '--zzzzzzzz'\n"},
      // an unknown short option is named with the verb's short ones (CLI11
      // said that --robot was missing, or "The following argument was not
      // expected: -y"); a negative number stays a value ("--checkpoint -1"
      // above)
      {"identify -y --out OUT " + good_log,
       "hosmo: error: identify: unknown option '-y'; the short options of 'identify' are -h, "
       "-o, -j, -q (the others are long: --name)"},
      {"identify --robot " + comau + " --out OUT -Zq " + good_log, "identify: unknown option '-Z'"},
      // a log after --position-noise V, with an option after it, is taken as
      // one more variance
      {"identify --robot " + comau + " --out OUT --method eiv --position-noise 1e-6 " + good_log +
           " --quiet",
       "is not a number ('" + good_log +
           "' is a file, taken as one more value of --position-noise, which takes every value "
           "that follows it: give the logs before --position-noise, or end its list with '--')"},
      // one log too many, and an option without its value, in hosmo's words
      {"observe --config " + observer + " --out OUT " + good_log + " " + good_log + "x",
       "observe: The following argument was not expected: " + good_log +
           "x (observe takes one log: run it once per log)"},
      {"identify --robot " + comau + " --out OUT " + good_log + " --seed",
       "identify: --seed: its value is missing (INT:NONNEGATIVE)"},
      // a single option given twice (CLI11: "At Most 1 required but received 2")
      {"observe --config " + observer + " --config " + observer + " --out OUT " + good_log,
       "hosmo: error: observe: --config: given 2 times; give it once"},
      {"export --model " + model + " --out OUT --margin -inf",
       "export: --margin: '-inf' is not a finite number"},
      {"", "hosmo: error: give a verb: simulate, identify,"},
  };
  // Every input before and after: the same bytes (and no leftover file).
  const auto before = snapshot(dir);
  const std::vector<std::string> shared = {good_log, comau, config("tests/data/tuning_small.yaml")};
  const auto shared_before = snapshot_files(shared);
  int i = 0;
  for (const auto& c : cases) {
    const fs::path out = dir / ("out" + std::to_string(++i));
    std::string cmd = c.command;
    if (const auto at = cmd.find("OUT"); at != std::string::npos) cmd.replace(at, 3, out.string());
    const RunResult r = run(cmd);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos)
        << cmd << "\nexpected '" << c.expect << "' in:\n"
        << r.output;
    EXPECT_EQ(r.output.find("Logging before InitGoogleLogging"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << cmd;
    EXPECT_TRUE(snapshot(dir) == before) << cmd << "\nchanged a file in " << dir;
  }
  EXPECT_TRUE(snapshot_files(shared) == shared_before);
  fs::remove_all(dir);
}

/// report scores with evaluate's warm-up: the start-up transient's alarms
/// are false alarms with --warmup 0 in both, and none by default in both.
TEST(Cli, ReportScoresWithTheWarmupOfEvaluate) {
  const fs::path dir = hosmo::test::scratch_dir("cli_report_warmup");
  const std::string model = (dir / "m.yaml").string(), obs = (dir / "o.yaml").string();
  const std::string diag = (dir / "d.csv").string(), log = config("datasets/comau/paper_exp.csv");
  ASSERT_EQ(run("identify -q --robot " + config("configs/robots/comau_smart3.yaml") + " --out " +
                model + " " + config("datasets/comau/excitation.csv"))
                .code,
            0);
  ASSERT_EQ(run("export -q --model " + model + " --calibrate " +
                config("datasets/comau/excitation.csv") + " --out " + obs)
                .code,
            0);
  ASSERT_EQ(run("observe -q --config " + obs + " --out " + diag + " " + log).code, 0);
  for (const std::string warmup : {"0", "1"}) {
    const RunResult ev =
        run("evaluate --json --warmup " + warmup + " --diag " + diag + " --truth " + log);
    ASSERT_EQ(ev.code, 0) << ev.output;
    const std::size_t at = ev.output.find("\"false_alarms\": [");
    ASSERT_NE(at, std::string::npos) << ev.output;
    std::string counts = ev.output.substr(at + 17, ev.output.find(']', at) - at - 17);
    std::erase(counts, ' ');
    std::replace(counts.begin(), counts.end(), ',', ' ');
    const fs::path out = dir / ("r" + warmup);
    const RunResult r = run("report -q --no-plots --warmup " + warmup + " --diag " + diag +
                            " --truth " + log + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(slurp(out / "index.html").find("False alarms per joint: " + counts + ";"),
              std::string::npos)
        << warmup << ": evaluate said " << counts;
    if (warmup == "0")
      EXPECT_NE(counts, "0 0 0");  // the start-up alarms are there to count
    else
      EXPECT_EQ(counts, "0 0 0");
  }
  fs::remove_all(dir);
}

/// A report goes into a new folder, an existing one without report entries
/// (its files are kept), or a previous report's (replaced, the rest kept).
TEST(Cli, ReportReplacesOnlyAPreviousReport) {
  const fs::path dir = hosmo::test::scratch_dir("cli_report_dir");
  const std::string model = (dir / "m.yaml").string();
  ASSERT_EQ(run("identify -q --robot " + config("configs/robots/comau_smart3.yaml") + " --out " +
                model + " " + config("datasets/comau/excitation.csv"))
                .code,
            0);
  const fs::path out = dir / "project";
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "mine";
  const std::string cmd = "report -q --no-plots --model " + model + " --out " + out.string();
  RunResult r = run(cmd);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(slurp((out / "notes.txt").string()), "mine");
  ASSERT_TRUE(fs::is_regular_file(out / "index.html"));
  // Again: the folder is now a report's, and its entries are replaced.
  std::ofstream(out / "data" / "stale.txt") << "old";
  r = run(cmd);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "data" / "stale.txt"));
  EXPECT_EQ(slurp((out / "notes.txt").string()), "mine");
  // An index.html that is a FIFO is not opened (that would wait) and is kept.
  {
    const fs::path fifo_dir = dir / "fifo_report";
    fs::create_directories(fifo_dir);
    ASSERT_EQ(::mkfifo((fifo_dir / "index.html").c_str(), 0600), 0);
    r = run("report -q --no-plots --model " + model + " --out " + fifo_dir.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("not a previous hosmo report"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::is_fifo(fifo_dir / "index.html"));
  }
  // The same folder once its index.html is the user's own is refused.
  std::ofstream(out / "index.html") << "<html><title>my site</title></html>";
  r = run(cmd);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("not a previous hosmo report"), std::string::npos) << r.output;
  EXPECT_EQ(slurp((out / "index.html").string()), "<html><title>my site</title></html>");
  EXPECT_TRUE(fs::is_directory(out / "data"));
  fs::remove_all(dir);
}

/// Odd but valid input is accepted, and devices/FIFOs are written in place.
TEST(Cli, OddButValidInputsAndOutputsInPlace) {
  const fs::path dir = hosmo::test::scratch_dir("cli_odd");
  const std::string comau = config("configs/robots/comau_smart3.yaml");
  const std::string exc = config("datasets/comau/excitation.csv");
  const std::string log = config("datasets/comau/paper_exp.csv");
  const std::string model = (dir / "m.yaml").string(), obs = (dir / "o.yaml").string();
  // A robot file with a UTF-8 byte-order mark.
  std::ofstream(dir / "bom.yaml") << "\xEF\xBB\xBF" << slurp(comau);
  ASSERT_EQ(
      run("identify -q --robot " + (dir / "bom.yaml").string() + " --out " + model + " " + exc)
          .code,
      0);
  ASSERT_EQ(run("export -q --model " + model + " --out " + obs).code, 0);
  // /dev/null stays a character device.
  RunResult r = run("observe -q --config " + obs + " --out /dev/null " + log);
  EXPECT_EQ(r.code, 0) << r.output;
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // A stream with CRLF line ends gives the file run's rows.
  const std::string text = slurp(log);
  std::string crlf;
  for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  std::ofstream(dir / "crlf.csv") << crlf;
  r = run("observe -q --config " + obs + " --out - - < " + (dir / "crlf.csv").string());
  ASSERT_EQ(r.code, 0) << r.output.substr(0, 300);
  ASSERT_EQ(
      run("observe -q --config " + obs + " --out " + (dir / "d.csv").string() + " " + log).code, 0);
  const std::string file = slurp(dir / "d.csv");
  EXPECT_EQ(r.output.substr(r.output.find("t,alarm1")), file.substr(file.find("t,alarm1")));
  // A stream into a regular file that fails half-way leaves the old file untouched.
  std::ofstream(dir / "keep.csv") << "precious\n";
  std::ofstream(dir / "half.csv")
      << "t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,600,50,3\n0.001,x,0,0,1,1,1\n";
  r = run("observe --config " + obs + " --out " + (dir / "keep.csv").string() + " - < " +
          (dir / "half.csv").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(slurp(dir / "keep.csv"), "precious\n");
  // evaluate prints delays at the resolution that means something (0.1 ms).
  r = run("evaluate --diag " + (dir / "d.csv").string() + " --truth " + log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("0000 "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(".0 "), std::string::npos) << r.output;
  // Only the files written above are left: no temporary file.
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

}  // namespace

// The UR5e with no armature in its robot file (UR publishes none): on its
// excitation, the unconstrained fit without the armature columns gives a
// B(q) that is not positive definite somewhere; --physical makes every link
// a rigid body, so B(q) is positive definite, and says which links the
// unconstrained fit left infeasible.  A planar arm is refused.
TEST(Cli, PhysicalMakesAUr5eWithoutArmatureARigidBodyPerLink) {
  const fs::path dir =
      fs::temp_directory_path() / ("hosmo_cli_physical_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ifstream in(config("configs/robots/ur5e.yaml"));
    std::ofstream out(dir / "ur5e.yaml");
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("armature:", 0) != 0) out << line << "\n";
  }
  const std::string log = (dir / "excitation.csv").string();
  ASSERT_EQ(
      run("simulate " + config("configs/scenarios/ur5e_excitation.yaml") + " --quiet --out " + log)
          .code,
      0);
  const std::string identify =
      "identify --robot " + (dir / "ur5e.yaml").string() + " --extras coulomb ";
  const auto plain = run(identify + "--out " + (dir / "m0.yaml").string() + " " + log);
  ASSERT_EQ(plain.code, 0) << plain.output;
  EXPECT_NE(plain.output.find("is not positive definite"), std::string::npos) << plain.output;
  const auto phys =
      run(identify + "--physical --json --out " + (dir / "m1.yaml").string() + " " + log);
  ASSERT_EQ(phys.code, 0) << phys.output;
  EXPECT_EQ(phys.output.find("is not positive definite"), std::string::npos) << phys.output;
  EXPECT_NE(phys.output.find("\"method\": \"ml+physical\""), std::string::npos) << phys.output;
  EXPECT_NE(phys.output.find("not a rigid body for link(s)"), std::string::npos) << phys.output;
  EXPECT_NE(slurp(dir / "m1.yaml").find("method: ml+physical"), std::string::npos);

  const auto planar =
      run("identify --robot " + config("configs/robots/comau_smart3.yaml") + " --physical --out " +
          (dir / "p.yaml").string() + " " + config("datasets/comau/excitation.csv"));
  EXPECT_EQ(planar.code, 2);
  EXPECT_NE(planar.output.find("--physical needs a spatial arm"), std::string::npos)
      << planar.output;
  EXPECT_FALSE(fs::exists(dir / "p.yaml"));
  fs::remove_all(dir);
}
