/// @file
/// The hosmo program end to end: help, version, exit codes, and that bad
/// input leaves no output file behind.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int code;
  std::string output;  // stdout and stderr together
};

RunResult run(const std::string& args) {
  const std::string cmd = std::string(HOSMO_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

TEST(Cli, HelpAndVersion) {
  const RunResult h = run("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("simulate"), std::string::npos);
  const RunResult v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("hosmo 0."), std::string::npos);
  const RunResult s = run("simulate --help");
  EXPECT_EQ(s.code, 0);
  EXPECT_NE(s.output.find("Example:"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("simulate").code, 2);
}

TEST(Cli, SimulateWritesALog) {
  const fs::path out = fs::temp_directory_path() / "hosmo_cli_sim.csv";
  fs::remove(out);
  const fs::path sc = fs::temp_directory_path() / "hosmo_cli_short.yaml";
  {
    std::ifstream in(config("configs/scenarios/paper_exp.yaml"));
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    s.replace(s.find("duration: 13"), 12, "duration: 0.5");
    s.replace(s.find("../robots/"), 10, config("configs/robots/"));
    std::ofstream(sc) << s;
  }
  const RunResult r = run("simulate " + sc.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  std::ifstream in(out);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "# format: hosmo-log/1");
  fs::remove(out);
  fs::remove(sc);
}

TEST(Cli, BadScenarioExitsTwoAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "hosmo_cli_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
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
  const fs::path dir = fs::temp_directory_path() / "hosmo_cli_ow";
  fs::remove_all(dir);
  fs::create_directories(dir);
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
  const fs::path dir = fs::temp_directory_path() / "hosmo_cli_ident";
  fs::remove_all(dir);
  fs::create_directories(dir);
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
  fs::remove_all(dir);
}

TEST(Cli, IdentifyBadInputsExitTwoAndWriteNothing) {
  const fs::path dir = fs::temp_directory_path() / "hosmo_cli_ident_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string out = (dir / "m.yaml").string();
  const std::string comau = config("configs/robots/comau_smart3.yaml");
  struct Case {
    std::string args, expect;
  };
  std::ofstream(dir / "short.csv")
      << "t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n";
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
  };
  for (const auto& c : cases) {
    const auto r = run("identify --out " + out + " " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(dir);
}

TEST(Cli, ExciteWritesATrajectory) {
  const fs::path out = fs::temp_directory_path() / "hosmo_cli_traj.yaml";
  fs::remove(out);
  const auto r = run("excite --robot " + config("configs/robots/comau_smart3.yaml") +
                     " --max-evals 300 --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  std::ifstream in(out);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(s.find("format: hosmo-trajectory/1"), std::string::npos);
  EXPECT_NE(s.find("kind: fourier"), std::string::npos);
  fs::remove(out);
}

}  // namespace

namespace {

TEST(Cli, ExportObserveEvaluateAndStream) {
  const fs::path dir = fs::temp_directory_path() / "hosmo_cli_obs";
  fs::remove_all(dir);
  fs::create_directories(dir);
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
  r = run("observe --config " + obs + " --out " + diag + " " + run_log);
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("evaluate --json --diag " + diag + " --truth " + run_log);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("\"missed\": 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"false_alarms\": [0, 0, 0]"), std::string::npos) << r.output;
  // Stream: the same rows through stdin give the same estimates as the file run.
  r = run("observe --config " + obs + " --out - - < " + run_log);
  ASSERT_EQ(r.code, 0) << r.output.substr(0, 400);
  std::ifstream in(diag);
  std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string body = file.substr(file.find("t,alarm1"));
  EXPECT_EQ(r.output.substr(r.output.find("t,alarm1")), body);
  // A non-finite sample in a stream is reported with its line and stops it.
  std::ofstream(dir / "bad.csv")
      << "t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,600,50,3\n0.001,0,nan,0,600,50,3\n";
  r = run("observe --config " + obs + " --out - - < " + (dir / "bad.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("<stdin>:3: non-finite sample"), std::string::npos) << r.output;
  // A config of another format version is refused.
  std::ofstream(dir / "v2.yaml") << "format: hosmo-observer/2\n";
  r = run("observe --config " + (dir / "v2.yaml").string() + " --out " + (dir / "x.csv").string() +
          " " + run_log);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("expected 'hosmo-observer/1'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
  fs::remove_all(dir);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// The `observer:` section of a config (gains, filters, thresholds).
std::string observer_section(const fs::path& p) {
  const std::string s = slurp(p);
  const auto a = s.find("observer:"), b = s.find("provenance:");
  return a == std::string::npos || b == std::string::npos ? "" : s.substr(a, b - a);
}

TEST(Cli, TuneIsDeterministicAndItsStartIsWhatExportWrites) {
  const fs::path dir = fs::temp_directory_path() / "hosmo_cli_tune";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string model = (dir / "model.yaml").string();
  ASSERT_EQ(run("identify --quiet --robot " + config("configs/robots/comau_smart3.yaml") +
                " --out " + model + " " + config("datasets/comau/excitation.csv"))
                .code,
            0);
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
  EXPECT_NE(slurp(dir / "h.csv").find("evaluation,objective,best\n1,"), std::string::npos);
  EXPECT_NE(slurp(dir / "s.csv").find("holdout,optimum,holdout/s9/ramp/j3,3,"), std::string::npos);

  // --max-evals 0 writes the rule-based start: export on the same fault-free
  // runs writes the same observer.
  ASSERT_EQ(run(common + " --max-evals 0 --out " + (dir / "start.yaml").string() +
                " --write-logs " + (dir / "logs").string())
                .code,
            0);
  ASSERT_TRUE(fs::exists(dir / "logs" / "tuning_s1_fault_free1.csv"));
  ASSERT_EQ(run("export --model " + model + " --out " + (dir / "export.yaml").string() +
                " --calibrate " + (dir / "logs" / "tuning_s1_fault_free1.csv").string())
                .code,
            0);
  EXPECT_FALSE(observer_section(dir / "start.yaml").empty());
  EXPECT_EQ(observer_section(dir / "start.yaml"), observer_section(dir / "export.yaml"));
  EXPECT_NE(observer_section(dir / "start.yaml"), observer_section(dir / "t1.yaml"));

  // Bad input: exit 2, a message that names the rule, no output file.
  auto bad = [&](const std::string& text, const std::string& extra, const std::string& expect) {
    const fs::path f = dir / "bad_set.yaml";
    std::string s = text;
    std::ofstream(f) << s;
    const fs::path out = dir / "bad_out.yaml";
    const RunResult r = run("tune --quiet --model " + model + " --scenarios " + f.string() +
                            " --out " + out.string() + " " + extra);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << expect;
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

/// Bad input across every verb, as a table: each row's files are written,
/// the command must exit 2, print the expected message (file, field or rule)
/// and leave no output file.
TEST(Cli, BadInputTableEveryVerb) {
  const fs::path dir = fs::temp_directory_path() / "hosmo_cli_bad_table";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto file = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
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
  std::string rows;
  for (int k = 0; k < 40; ++k) rows += std::to_string(0.001 * k) + ",0.1,0.2,0.3,1,2,3\n";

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
  };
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
    EXPECT_FALSE(fs::exists(out)) << cmd;
  }
  fs::remove_all(dir);
}

}  // namespace
