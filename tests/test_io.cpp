/// @file
/// CSV reader/writer, robot and scenario loaders: round trips and the error
/// message of every kind of bad input.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "hosmo/core/error.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/json.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/model.hpp"
#include "hosmo/io/observer.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/io/tune_history.hpp"

namespace {

using namespace hosmo;
namespace fs = std::filesystem;

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

/// A scratch folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    // Suite, name and process: Robot.X and Scenario.X run at once under ctest -j.
    const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("hosmo_test_" + std::string(t->test_suite_name()) + "_" +
                                         t->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Expects `f` to throw InputError whose message contains every fragment.
template <typename F>
void expect_input_error(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string m = e.what();
    for (const auto& frag : fragments)
      EXPECT_NE(m.find(frag), std::string::npos) << "message: " << m << "\nmissing: " << frag;
  }
}

TEST(Csv, ParsesCommentsHeaderAndNumbers) {
  const CsvTable t = parse_csv("# format: hosmo-log/1\n#x\nt,q1\n0,1.5\n0.001,-2e-3\n\n", "a.csv");
  ASSERT_EQ(t.comments.size(), 2u);
  EXPECT_EQ(t.comments[0], "format: hosmo-log/1");
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.values[1][1], -2e-3);
}

TEST(Csv, HeaderAsTheLastLineWithoutNewline) {
  // Found by fuzz_csv: the row count read one byte past the text.
  const std::string text = "# c\nt,q1";  // no '\n' after the header
  const CsvTable t = parse_csv(std::string_view(text.data(), text.size()), "h.csv");
  EXPECT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.rows(), 0u);
  const CsvTable u = parse_csv("t,q1\n1,2", "h.csv");
  EXPECT_EQ(u.rows(), 1u);
}

TEST(Csv, FormatRoundTripsExactly) {
  CsvTable t;
  t.add("t", {0.0, 0.1, 1.0 / 3.0});
  t.add("x", {-1e-300, 6.02214076e23, 0.1 + 0.2});
  const CsvTable back = parse_csv(format_csv(t), "mem");
  for (int c = 0; c < 2; ++c)
    for (int r = 0; r < 3; ++r) EXPECT_EQ(back.values[c][r], t.values[c][r]);
}

TEST(Csv, TextInANumberFieldNamesLineAndColumn) {
  expect_input_error([] { (void)parse_csv("t,q1\n0,1\n0.1,abc\n", "bad.csv"); },
                     {"bad.csv:3", "field 'q1'", "'abc' is not a number"});
}

// Headers as other tools write them: pandas' unnamed row index first, names
// in double quotes; what is refused says what to fix.
TEST(Csv, HeadersOfPandasAndQuotedNamesAreReadAndSemicolonsNamed) {
  const CsvTable p = parse_csv(",t,q1\n0,0,1.5\n1,0.001,2\n", "p.csv");
  ASSERT_EQ(p.columns.size(), 2u);  // the index is not read
  EXPECT_EQ(p.columns[0], "t");
  EXPECT_EQ(p.values[0][1], 0.001);
  EXPECT_EQ(p.values[1][1], 2.0);
  const CsvTable q = parse_csv("\"t\", \"q1\"\n0,1.5\n", "q.csv");
  ASSERT_EQ(q.columns.size(), 2u);
  EXPECT_EQ(q.columns[1], "q1");
  EXPECT_EQ(q.values[1][0], 1.5);
  expect_input_error([] { (void)parse_csv("t,,q1\n0,0,1\n", "e.csv"); },
                     {"e.csv:1", "empty column name", "only the first column may be unnamed"});
  expect_input_error([] { (void)parse_csv(",\n0,0\n", "e.csv"); }, {"e.csv:1", "empty column"});
  expect_input_error([] { (void)parse_csv("\"t,q1\"\n0,1\n", "u.csv"); },
                     {"u.csv:1", "quote or a comma inside"});
  expect_input_error([] { (void)parse_csv("t;q1;q2\n0;1;2\n", "s.csv"); },
                     {"s.csv:1", "one column holding ';'", "comma-separated"});
  expect_input_error([] { (void)parse_csv("t\tq1\n0\t1\n", "b.csv"); },
                     {"b.csv:1", "one column holding '\\t'"});
  expect_input_error([] { (void)parse_csv("t,\"t\"\n0,1\n", "d.csv"); },
                     {"d.csv:1", "field 't'", "twice"});
}

// The hint of a missing column fits the file: a log's says how another
// layout is mapped, another file's asks whether it is the file expected.
TEST(Csv, AMissingColumnsHintFitsTheFile) {
  const CsvTable t = parse_csv("t,alarm1\n0,0\n", "d.csv");
  const auto message = [&](std::string_view kind) {
    try {
      (void)t.require("fault_est1", kind);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({}).find("mapped by the robot file's log_columns)"), std::string::npos);
  const std::string m = message("observe's output (hosmo-diagnosis/1)");
  EXPECT_NE(m.find("(header has: t,alarm1; is it observe's output (hosmo-diagnosis/1)?)"),
            std::string::npos)
      << m;
  EXPECT_EQ(m.find("log_columns"), std::string::npos) << m;
}

TEST(Csv, AMissingColumnNamesTheHeaderCutToAFewHundredBytes) {
  // "txx": byte 300 of the header is then the second byte of an é.
  std::string header = "txx", row = "0";
  for (int i = 0; i < 500; ++i) header += ",é" + std::to_string(i), row += ",1";
  const CsvTable t = parse_csv(header + "\n" + row + "\n", "wide.csv");
  try {
    (void)t.require("q1");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("field 'q1': required column is missing (header has: txx,é0,é1,"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("... (" + std::to_string(header.size()) + " bytes)"), std::string::npos) << m;
    EXPECT_LT(m.size(), 500u) << m;
    // The cut is at a character's start: the last character before "..." is whole.
    const auto dots = m.find("... (");
    auto lead = dots - 1;
    while ((static_cast<unsigned char>(m[lead]) & 0xC0) == 0x80) --lead;
    const unsigned char b = static_cast<unsigned char>(m[lead]);
    const std::size_t length = b < 0x80 ? 1 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : 4;
    EXPECT_EQ(dots - lead, length) << m;
  }
}

TEST(Csv, RaggedRowsAreRejected) {
  expect_input_error([] { (void)parse_csv("t,q1,q2\n0,1\n", "r.csv"); },
                     {"r.csv:2", "2 fields", "header has 3"});
  expect_input_error([] { (void)parse_csv("t,q1\n0,1,2\n", "r.csv"); }, {"r.csv:2", "more fields"});
}

TEST(Csv, EmptyOrBinaryFilesAreRejected) {
  expect_input_error([] { (void)parse_csv("", "e.csv"); }, {"e.csv", "empty"});
  TempDir d;
  const std::string p = d.write("bin.csv", std::string("t,q\0\x01\x02", 7));
  expect_input_error([&] { (void)read_csv(p); }, {"bin.csv", "not a CSV"});
  expect_input_error([&] { (void)read_csv(d.file("missing.csv")); },
                     {"missing.csv", "no such file"});
}

TEST(Log, MissingColumnNaNAndTimeOrderAreRejected) {
  const RobotDescription robot = load_robot(config("configs/robots/comau_smart3.yaml"));
  expect_input_error(
      [&] { (void)to_joint_log(parse_csv("t,q1,q2,q3,tau1,tau2\n0,0,0,0,0,0\n", "m.csv"), robot); },
      {"m.csv", "field 'tau3'", "missing"});
  expect_input_error(
      [&] {
        (void)to_joint_log(
            parse_csv("t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,0,0,0\n0.001,0,nan,0,0,0,0\n", "n.csv"),
            robot);
      },
      {"n.csv:3", "field 'q2'", "not a finite number"});
  expect_input_error(
      [&] {
        (void)to_joint_log(
            parse_csv("t,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n", "o.csv"), robot);
      },
      {"o.csv:3", "field 't'", "not strictly increasing"});
  // Epoch stamps (libfranka's): the message shows the two stamps in full, not
  // as one rounded figure twice.
  expect_input_error(
      [&] {
        (void)to_joint_log(parse_csv("t,q1,q2,q3,tau1,tau2,tau3\n1765000000.002,0,0,0,0,0,0\n"
                                     "1765000000.001,0,0,0,0,0,0\n",
                                     "e.csv"),
                           robot);
      },
      {"e.csv:3", "field 't'", "(1765000000.001 after 1765000000.002)"});
  // The message names the whole header, also columns the log does not need.
  expect_input_error(
      [&] {
        (void)to_joint_log(parse_csv("time,q1,q2,q3,tau1,tau2,tau3\n0,0,0,0,0,0,0\n", "h.csv"),
                           robot);
      },
      {"h.csv", "field 't'", "header has: time,q1,", "log_columns"});
}

TEST(Log, DoublePendulumColumnMapAndOffset) {
  const RobotDescription robot = load_robot(config("configs/robots/double_pendulum.yaml"));
  const JointLog log =
      to_joint_log(parse_csv("time,pos_meas1,pos_meas2,vel_meas1,vel_meas2,tau_meas1,tau_meas2\n"
                             "0,0.1,0.2,1,2,0.5,0.25\n0.0033,0.1,0.2,1,2,0.5,0.25\n",
                             "dp.csv"),
                   robot);
  EXPECT_NEAR(log.q(0, 0), 0.1 - M_PI / 2, 1e-15);  // hanging down is −π/2 here
  EXPECT_NEAR(log.q(1, 0), 0.2, 1e-15);
  EXPECT_EQ(log.dq(1, 1), 2.0);
  EXPECT_EQ(log.tau(0, 0), 0.5);
}

TEST(Robot, ComauFileHoldsTableII) {
  const RobotDescription r = load_robot(config("configs/robots/comau_smart3.yaml"));
  ASSERT_EQ(r.joints, 3);
  EXPECT_EQ(r.parameters.size(), 9);
  EXPECT_EQ(r.parameters(2), 87.91);
  EXPECT_EQ(r.variances(2), 0.2);
  EXPECT_EQ(r.parameter_names[0], "gamma1");
  EXPECT_EQ(r.torque_limits(0), 1825);
  EXPECT_EQ(r.reducer_ratios(2), 37);
  EXPECT_EQ(r.resolver_bits, 16);
  EXPECT_EQ(r.dac_bits, 12);
  EXPECT_EQ(r.sample_time, 0.001);
}

const char* kRobot = R"(format: hosmo-robot/1
joints: 2
lengths: [0.3, 0.2]
parameters:
  values: [0.02, 0.13, 0.35, 0.11, 0.001, 0.001]
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  if (p == std::string::npos) throw std::logic_error("fixture text not found: " + from);
  return s.replace(p, from.size(), to);
}

TEST(Robot, BadInputsNameFileLineFieldAndRule) {
  TempDir d;
  EXPECT_NO_THROW((void)load_robot(d.write("ok.yaml", kRobot)));
  // An end marker or an empty document after the one is not a second one.
  EXPECT_NO_THROW((void)load_robot(d.write("end.yaml", std::string(kRobot) + "...\n")));
  EXPECT_NO_THROW((void)load_robot(d.write("trail.yaml", std::string(kRobot) + "---\n# c\n")));
  struct Case {
    std::string from, to;
    std::initializer_list<std::string> expect;
  };
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {replace(kRobot, "joints: 2\n", ""), {"field 'joints'", "missing"}},
      {replace(kRobot, "lengths:", "lenghts:"), {"field 'lengths'", "missing"}},
      {replace(kRobot, "joints: 2\n", "joints: 2\ncolour: red\n"),
       {":3", "field 'colour'", "unknown key"}},
      {replace(kRobot, "joints: 2", "joints: two"), {":2", "field 'joints'", "not an integer"}},
      {std::string(kRobot) + "sample_time: 1\n",
       {"field 'sample_time'", "must be in (0, 0.1] s (the controller period: 10 Hz or faster)"}},
      {replace(kRobot, "[0.3, 0.2]", "[0.3, -0.2]"), {":3", "field 'lengths'", "positive"}},
      {replace(kRobot, "[0.3, 0.2]", "[0.3]"), {"field 'lengths'", "expected 2 values"}},
      {replace(kRobot, "0.02, 0.13", "0.02, 0.01"), {"parameters.values", "not positive definite"}},
      {replace(kRobot, "hosmo-robot/1", "hosmo-robot/9"), {"field 'format'", "hosmo-robot/1"}},
      {replace(kRobot, "parameters:\n  values: [0.02, 0.13, 0.35, 0.11, 0.001, 0.001]\n",
               "links:\n  - {mass: -1, com: 0.1}\n  - {mass: 1, com: 0.1}\n"),
       {"links[0].mass", "non-negative"}},
      {std::string("a: [1, 2"), {"not valid YAML"}},
      // A second document would be ignored, with the settings in it.
      {std::string(kRobot) + "---\njoints: 3\n", {"a second YAML document"}},
      // 2^32 + 16 is refused, not read as 16.
      {std::string(kRobot) + "sensors: {resolver_bits: 4294967312}\n",
       {"resolver_bits", "4294967312 is out of range"}},
      // Integers are decimal: no hexadecimal or octal spellings, no exponent.
      {replace(kRobot, "joints: 2", "joints: 0x2"),
       {":2", "field 'joints'", "'0x2' is not an integer (decimal digits, like 12)"}},
      {replace(kRobot, "joints: 2", "joints: 0o2"), {":2", "field 'joints'", "not an integer"}},
      {replace(kRobot, "joints: 2", "joints: 2e0"), {":2", "field 'joints'", "not an integer"}},
      {replace(kRobot, "joints: 2", "joints: +-2"), {":2", "field 'joints'", "not an integer"}},
      {replace(kRobot, "joints: 2", "joints: 99999999999999999999"),
       {":2", "field 'joints'", "past the range of a whole number"}},
  };
  // A leading zero is a decimal digit, as in YAML 1.2 and as real fields
  // read it: yaml-cpp's own conversion read 010 as octal 8 and refused 08.
  for (const auto& [text, bits] :
       std::vector<std::pair<std::string, int>>{{"010", 10}, {"08", 8}, {"+12", 12}, {"0", 0}})
    EXPECT_EQ(load_robot(d.write("bits.yaml",
                                 std::string(kRobot) + "sensors: {resolver_bits: " + text + "}\n"))
                  .resolver_bits,
              bits)
        << text;
  int i = 0;
  for (const auto& [text, frags] : cases) {
    const std::string p = d.write("bad" + std::to_string(i++) + ".yaml", text);
    try {
      (void)load_robot(p);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(p), std::string::npos) << m;
      for (const auto& f : frags)
        EXPECT_NE(m.find(f), std::string::npos) << m << "\nmissing: " << f;
    }
  }
}

// Two inputs on which YAML::LoadAll (used for one day to find a second
// document) made empty documents without end, found by fuzz_observer and
// fuzz_scenario: each is refused at once now (ctest's timeout fails a hang).
TEST(TuneHistory, WrittenHistoryReadsBackToTheLastBit) {
  // Points and objectives the optimiser could give, the hard ones to round
  // trip among them: shortest forms, subnormals, huge and negative values.
  TuneReplay r;
  r.variables = {"ln_alpha1", "a1", "margin"};
  r.start = 4321.125;
  r.start_x = {0.1, -2.5e-310, 1.7976931348623157e308};
  r.objective = {5000, 1.0 / 3.0, 0.1 + 0.2};
  r.x = {{1, 2, 3}, {-0.0, 5e-324, std::nextafter(1.0, 2.0)}, {1e-5, -7, 0.3}};
  const std::string text = history_csv(r, "stopped by signal 2 (Interrupt) after 3 of 9");
  EXPECT_EQ(text.rfind("# format: hosmo-tune-history/1\n", 0), 0u) << text;
  // The best column is the running minimum, starting from row 0's objective.
  EXPECT_NE(text.find("\n1,5000,4321.125,1,2,3\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n2,0.3333333333333333,0.3333333333333333,-0,5e-324,"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\n3,0.30000000000000004,0.30000000000000004,1e-05,"), std::string::npos)
      << text;
  const TuneReplay h = tune_history_from(parse_csv(text, "h.csv"));
  EXPECT_EQ(h.source, "h.csv");
  EXPECT_EQ(h.variables, r.variables);
  EXPECT_EQ(h.first_line, 5);  // two comments and the note, the header, then row 0
  EXPECT_EQ(h.start, r.start);
  ASSERT_EQ(h.start_x.size(), r.start_x.size());
  for (std::size_t c = 0; c < r.start_x.size(); ++c)
    EXPECT_EQ(std::memcmp(&h.start_x[c], &r.start_x[c], sizeof(double)), 0) << c;
  EXPECT_EQ(h.objective, r.objective);
  ASSERT_EQ(h.x.size(), r.x.size());
  for (std::size_t k = 0; k < r.x.size(); ++k)
    for (std::size_t c = 0; c < r.variables.size(); ++c)  // -0.0 keeps its sign too
      EXPECT_EQ(std::memcmp(&h.x[k][c], &r.x[k][c], sizeof(double)), 0) << k << "," << c;
}

TEST(TuneHistory, OtherFilesNameTheirLineAndColumn) {
  const std::string head = "# format: hosmo-tune-history/1\n";
  auto refused = [](const std::string& text, std::initializer_list<std::string> said) {
    expect_input_error([&] { (void)tune_history_from(parse_csv(text, "h.csv")); }, said);
  };
  refused("evaluation,objective,best,x\n0,1,1,2\n", {"h.csv:1:", "not a tune --history file"});
  refused(head + "objective,evaluation,best,x\n0,1,1,2\n",
          {"h.csv:2: field 'evaluation':", "must begin evaluation,objective,best"});
  refused(head + "evaluation,objective\n0,1\n", {"h.csv:2: field 'best':"});
  refused(head + "evaluation,objective,best\n0,1,1\n", {"h.csv:2:", "no decision-variable"});
  refused(head + "evaluation,objective,best,x\n", {"h.csv:3:", "the history has no rows"});
  refused(head + "evaluation,objective,best,x\n0,1,1,2\n1,1,1,2\n3,1,1,2\n",
          {"h.csv:5: field 'evaluation':", "row 2 is evaluation 3"});
  refused(head + "evaluation,objective,best,x\n0,1,1,2\n1,nan,1,2\n", {"h.csv:4:"});
}

TEST(Yaml, InputsThatMadeLoadAllEndlessAreRefused) {
  const std::string dir = std::string(HOSMO_SOURCE_DIR) + "/tests/data/fuzz/";
  EXPECT_THROW((void)load_observer(dir + "observer-loadall-endless.yaml"), InputError);
  EXPECT_THROW((void)load_scenario(dir + "scenario-loadall-endless.yaml"), InputError);
}

// Aliases are read as what they stand for; nested ones that stand for 10⁹
// nodes in 300 bytes (a "billion laughs" file) are refused at once instead
// of being walked for ever.
TEST(Yaml, AliasesAreReadAndAnAliasBombIsRefused) {
  TempDir d;
  const RobotDescription r = load_robot(d.write("alias.yaml", R"(format: hosmo-robot/1
joints: 2
lengths: &l [0.3, 0.2]
links:
  - {mass: 0.5, com: 0.3, inertia: 0.01}
  - {mass: 0.6, com: 0.18, inertia: 0.004}
viscous: *l
)"));
  EXPECT_EQ(r.parameters(4), 0.3);
  EXPECT_EQ(r.parameters(5), 0.2);

  std::string bomb = "format: hosmo-robot/1\na0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (int i = 1; i <= 8; ++i) {
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  bomb += "joints: 2\nviscous: *a8\n";
  // Nesting past yaml-cpp's depth limit is said as such (it says "bad file").
  const std::string deep =
      "format: hosmo-robot/1\njoints: " + std::string(3000, '[') + std::string(3000, ']') + "\n";
  try {
    (void)load_robot(d.write("deep.yaml", deep));
    FAIL() << "3000 levels of nesting were read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("levels deep, past yaml-cpp's limit"), std::string::npos)
        << e.what();
  }
  const std::string p = d.write("bomb.yaml", bomb);
  try {
    (void)load_robot(p);
    FAIL() << "an alias bomb was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("aliases ('*name') expand the document past"),
              std::string::npos)
        << e.what();
  }
  // An alias inside its own anchor is a cycle: the duplicate-key walk
  // overflowed the stack on it (fuzz_scenario, 2026-12-21).
  try {
    (void)load_robot(d.write("cycle.yaml", "format: hosmo-robot/1\na: &a [1, *a]\njoints: 2\n"));
    FAIL() << "a cyclic alias was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nested more than 200 levels deep (an alias '*name' "
                                         "inside its own anchor's value?)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Robot, PhysicalLinksGiveBaseParameters) {
  TempDir d;
  const std::string p = d.write("links.yaml", R"(format: hosmo-robot/1
joints: 2
lengths: [0.3, 0.2]
links:
  - {mass: 0.5, com: 0.3, inertia: 0.01}
  - {mass: 0.6, com: 0.18, inertia: 0.004}
viscous: [0.1, 0.2]
)");
  const RobotDescription r = load_robot(p);
  const double I2 = 0.004 + 0.6 * 0.18 * 0.18, I1 = 0.01 + 0.5 * 0.09 + 0.6 * 0.09;
  EXPECT_NEAR(r.parameters(0), I2, 1e-15);
  EXPECT_NEAR(r.parameters(1), I1 + I2, 1e-15);
  EXPECT_NEAR(r.parameters(2), 0.5 * 0.3 + 0.6 * 0.3, 1e-15);
  EXPECT_NEAR(r.parameters(5), 0.2, 0);
}

const char* kScenario = R"(format: hosmo-scenario/1
robot: robot.yaml
duration: 1
trajectory:
  kind: quintic
  times: [0, 1]
  waypoints: [[0, 0], [0.5, -0.5]]
controller:
  kp: [100, 100]
  kd: [20, 20]
faults:
  - {joint: 2, kind: abrupt, start: 0.5, magnitude: 1}
)";

TEST(Scenario, BadInputsNameFileLineFieldAndRule) {
  TempDir d;
  d.write("robot.yaml", kRobot);
  d.write("limited.yaml", std::string(kRobot) + "torque_limits: [10, 5]\n");
  EXPECT_NO_THROW((void)load_scenario(d.write("ok.yaml", kScenario)));
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      // friction the joint's torque cannot overcome
      {replace(replace(kScenario, "robot.yaml", "limited.yaml"), "duration: 1",
               "duration: 1\nplant: {coulomb: [1, 6]}"),
       {":4", "field 'plant.coulomb'",
        "joint 2's 6 N·m is above its torque limit of 5 N·m (the robot file's torque_limits): "
        "the joint could not move"}},
      {replace(kScenario, "duration: 1", "duration: 1\nsample_time: 0.5"),
       {":4", "field 'sample_time'", "must be in (0, 0.1] s"}},
      {replace(kScenario, "duration: 1", "duration: 1\nplant: {coulomb: [1, -0.5]}"),
       {":4", "field 'plant.coulomb'", "joint 2's -0.5 N·m is outside [0, 1e7] N·m"}},
      {replace(kScenario, "joint: 2", "joint: 3"), {":12", "faults[0].joint", "does not exist"}},
      {replace(kScenario, "kind: abrupt", "kind: sudden"),
       {"faults[0].kind", "unknown fault kind"}},
      {replace(kScenario, "magnitude: 1", "magnitud: 1"), {"faults[0].magnitude", "missing"}},
      {replace(kScenario, "[100, 100]", "[100]"), {"controller.kp", "expected 2 values"}},
      {replace(kScenario, "duration: 1", "duration: soon"),
       {":3", "field 'duration'", "not a number"}},
      {replace(kScenario, "kind: quintic", "kind: spline"),
       {"trajectory.kind", "unknown trajectory kind"}},
      {replace(kScenario, "robot.yaml", "nothere.yaml"),
       {":2", "field 'robot'", "nothere.yaml: no such file"}},
      {replace(kScenario, "controller:", "controler:"), {"field 'controller'", "missing"}},
      {replace(kScenario, "duration: 1", "substeps: 4294967300\nduration: 1"),
       {"field 'substeps'", "4294967300 is out of range"}},
  };
  int i = 0;
  for (const auto& [text, frags] : cases) {
    const std::string p = d.write("bad" + std::to_string(i++) + ".yaml", text);
    try {
      (void)load_scenario(p);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const InputError& e) {
      const std::string m = e.what();
      for (const auto& f : frags)
        EXPECT_NE(m.find(f), std::string::npos) << m << "\nmissing: " << f;
    }
  }
}

TEST(Scenario, BundledScenariosLoad) {
  for (const char* s : {"excitation_exact", "excitation", "paper_sim", "paper_exp"}) {
    const Scenario sc = load_scenario(config(std::string("configs/scenarios/") + s + ".yaml"));
    EXPECT_EQ(sc.name, s);
    EXPECT_EQ(sc.robot.joints, 3);
  }
  const Scenario sim = load_scenario(config("configs/scenarios/paper_sim.yaml"));
  ASSERT_EQ(sim.faults.size(), 3u);
  EXPECT_EQ(sim.faults[0].kind, FaultSpec::Kind::sinusoidal);
  EXPECT_EQ(sim.faults[1].joint, 1);
}

TEST(AtomicWrite, ReplacesWholeFileAndRefusesToOverwriteAnInput) {
  TempDir d;
  const std::string p = d.write("out.csv", "old");
  write_file_atomic(p, "new content");
  std::ifstream in(p);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(s, "new content");
  expect_input_error([&] { write_file_atomic(p, "x", {p}); }, {"overwrite the input"});
  expect_input_error([&] { write_file_atomic(d.file("nofolder/x.csv"), "x"); }, {"does not exist"});
  int files = 0;
  for (const auto& e : fs::directory_iterator(d.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);  // no temporary left behind
}

}  // namespace

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("hosmo_policy_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

// --- the numeric-field policy --------------------------------------------------
TEST(NumberPolicy, FiniteInRangeNeverZeroedOrClamped) {
  double v = -1;
  EXPECT_EQ(hosmo::parse_number("1.5", v), hosmo::NumberError::none);
  EXPECT_EQ(v, 1.5);
  EXPECT_EQ(hosmo::parse_number(" +2e3 ", v), hosmo::NumberError::none);
  EXPECT_EQ(v, 2000.0);
  // One sign: "+-5" was read as -5.
  EXPECT_EQ(hosmo::parse_number("+-5", v), hosmo::NumberError::not_a_number);
  EXPECT_EQ(hosmo::parse_number("-5", v), hosmo::NumberError::none);
  EXPECT_EQ(v, -5.0);
  EXPECT_EQ(hosmo::parse_number("1.7976931348623157e308", v), hosmo::NumberError::none);
  EXPECT_EQ(v, std::numeric_limits<double>::max());
  v = -1;
  EXPECT_EQ(hosmo::parse_number("1e999", v), hosmo::NumberError::out_of_range);
  EXPECT_EQ(hosmo::parse_number("-1e999", v), hosmo::NumberError::out_of_range);
  EXPECT_EQ(hosmo::parse_number("1.8e308", v), hosmo::NumberError::out_of_range);
  EXPECT_EQ(hosmo::parse_number("nan", v), hosmo::NumberError::not_finite);
  EXPECT_EQ(hosmo::parse_number("-inf", v), hosmo::NumberError::not_finite);
  EXPECT_EQ(hosmo::parse_number("infinity", v), hosmo::NumberError::not_finite);
  EXPECT_EQ(hosmo::parse_number("1e3x", v), hosmo::NumberError::not_a_number);
  EXPECT_EQ(hosmo::parse_number("", v), hosmo::NumberError::empty);
  // Underflow reads as the nearest double, as decimal conversion does.
  EXPECT_EQ(hosmo::parse_number("1e-999", v), hosmo::NumberError::none);
  EXPECT_EQ(v, 0.0);
  EXPECT_EQ(hosmo::parse_number("4e-320", v), hosmo::NumberError::none);
  EXPECT_GT(v, 0.0);
}

TEST(NumberPolicy, CsvRowsOfFileAndStreamShareOneParser) {
  const std::vector<std::string> names = {"t", "a", "b"};
  const std::vector<long> slot = {0, -1, 1};
  double out[2] = {0, 0};
  EXPECT_EQ(hosmo::parse_csv_row("1,x,2\r", names, slot, out, "s", 3), -1);  // CRLF, skipped column
  EXPECT_EQ(out[0], 1.0);
  EXPECT_EQ(out[1], 2.0);
  EXPECT_EQ(hosmo::parse_csv_row("1,0,nan", names, slot, out, "s", 3, true), 2);
  expect_input_error([&] { (void)hosmo::parse_csv_row("1,0,nan", names, slot, out, "s", 3); },
                     {"s:3", "field 'b'", "not a finite number"});
  expect_input_error([&] { (void)hosmo::parse_csv_row("1e999,0,1", names, slot, out, "s", 4); },
                     {"s:4", "field 't'", "out of range"});
  expect_input_error([&] { (void)hosmo::parse_csv_row("1,0", names, slot, out, "s", 5); },
                     {"s:5", "row has 2 fields"});
  // A UTF-8 byte-order mark before the header is skipped.
  const hosmo::CsvTable t = hosmo::parse_csv("\xEF\xBB\xBFt,a\n0,1\n", "bom");
  EXPECT_EQ(t.columns[0], "t");
}

// observe reads a log file line by line with LogStream's file rules: each
// text with one defect (or none) must be accepted or refused exactly as
// read_log() (parse_log) does it, with the same samples or the same
// message.  (With several defects, the line-by-line reader names the first
// in line order; parse_log checks every row's numbers before the columns,
// the time order and the ranges.)
TEST(LogStream, FileRulesAcceptAndRefuseAsReadLogDoes) {
  const RobotDescription robot = load_robot(config("configs/robots/comau_smart3.yaml"));
  const std::string h = "t,q1,q2,q3,tau1,tau2,tau3\n";
  const std::string a = "0,0.1,0.2,0.3,1,2,3\n", b = "0.001,0.1,0.2,0.3,1,2,3\n";
  const std::vector<std::string> texts = {
      h + a + b,                                               // plain
      "# a comment\n  \n\t\n\n" + h + a + b,                   // blank lines before the header
      h + a + b + "\n \n\t\n",                                 // blank lines at the end
      h + a + b + "\n",                                        // one at the end
      h + a + "\n" + b,                                        // an empty line inside the data
      h + a + " \t\n" + b,                                     // a line of blanks inside it
      h + a + "0.001,nan,0.2,0.3,1,2,3\n",                     // a NaN
      h + a + "0.001,0.1,inf,0.3,1,2,3\n",                     // an infinity
      h + a + "0.001,0.1,0.2,1e999,1,2,3\n",                   // out of range
      "t,q1,q2,q3,tau1,tau2\n0,0.1,0.2,0.3,1,2\n",             // a missing column
      "t,q1,q2,q3,tau1,tau2,tau3,x\n0,0.1,0.2,0.3,1,2,3,y\n",  // an unread column
      "t,q1,q2,q3,tau1,tau2,tau3\r\n0,0.1,0.2,0.3,1,2,3\r\n",  // CRLF
      "\xEF\xBB\xBF" + h + a,                                  // a byte-order mark
      h + a + "# a comment in the data\n",                     // a comment after the header
      h + a + "0.001,0.1,0.2\n",                               // a short row
      h + a + b + "0.0005,0.1,0.2,0.3,1,2,3\n",                // time going back
      h + a + "0.001,0.1,0.2,0.3,1e9,2,3\n",                   // over 100 × the torque limit
      h + "0,0.1,0.2,0.3,1,2,3",                               // no '\n' at the end
  };
  for (const std::string& text : texts) {
    std::string want_error, got_error;
    JointLog want;
    try {
      want = parse_log(text, "x.csv", robot, 0, /*motion_only=*/true);
    } catch (const InputError& e) {
      want_error = e.what();
    }
    std::vector<double> t;
    std::vector<Eigen::VectorXd> q, tau;
    try {
      LogStream s(robot, 0.0, "x.csv", LogStream::Rules::file);
      std::size_t p = 0;
      long line_no = 0;
      while (p < text.size()) {  // LogLines' split: the last line may lack its '\n'
        std::size_t e = text.find('\n', p);
        if (e == std::string::npos) e = text.size();
        const LogStream::Line kind = s.feed(std::string_view(text).substr(p, e - p), ++line_no);
        ASSERT_NE(kind, LogStream::Line::non_finite) << text;
        if (kind == LogStream::Line::sample) {
          t.push_back(s.t());
          q.push_back(s.q());
          tau.push_back(s.tau());
        }
        p = e + 1;
      }
    } catch (const InputError& e) {
      got_error = e.what();
    }
    if (want_error.empty() && got_error.empty() && t.empty()) continue;  // no header: the caller's
    EXPECT_EQ(got_error, want_error) << text;
    if (!want_error.empty() || !got_error.empty()) continue;
    ASSERT_EQ(static_cast<long>(t.size()), want.samples()) << text;
    for (long k = 0; k < want.samples(); ++k) {
      EXPECT_EQ(t[static_cast<std::size_t>(k)], want.t(k)) << text;
      EXPECT_EQ(q[static_cast<std::size_t>(k)], want.q.col(k)) << text;
      EXPECT_EQ(tau[static_cast<std::size_t>(k)], want.tau.col(k)) << text;
    }
  }
}

TEST(NumberPolicy, FormatRefusesNonFiniteValues) {
  hosmo::CsvTable t;
  t.add("t", {0.0, 0.001});
  t.add("x", {1.0, std::nan("")});
  try {
    (void)hosmo::format_csv(t);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("column 'x', data row 2 (t = 0.001)"), std::string::npos)
        << e.what();
  }
}

TEST(NumberPolicy, CsvRowFieldsReadAsParseNumberReadsThem) {
  // The row parser reads a plain number without parse_number's blank and
  // sign handling, and without looking for the field's comma first: every
  // field must still read as parse_number reads it, first, in the middle
  // (beside a column that is not read) and last in its row.
  const std::vector<std::string> names = {"a", "b", "c"};
  const std::vector<long> slot = {0, -1, 1};
  for (const std::string f :
       {"1.5",   "-0",     "0",   "+2",   " 3",     "4 ",     "\t5",
        "+ 6",   "-.5e-3", ".5",  "5.",   "1e-999", "4e-320", "1.7976931348623157e308",
        "1e999", "-1e999", "nan", "-inf", "0x10",   "1e3x",   "",
        "1.5e",  "1_0",    "--1", "+-1",  "1,5",    "1.5\r",  "1e+",
        "7e1,"}) {
    double want = 0;
    const NumberError e = parse_number(f, want);
    for (const int at : {0, 2}) {  // field a (first), field c (last)
      const std::string row = at == 0 ? f + ",x,8" : "8,x," + f;
      const std::string name = at == 0 ? "a" : "c";
      const std::string where = "'" + f + "' as field " + name;
      double out[2] = {-7, -7};
      const double& got = out[at == 0 ? 0 : 1];
      const double& other = out[at == 0 ? 1 : 0];
      if (f.find(',') != std::string::npos) {  // a comma is a field's end: one field too many
        expect_input_error([&] { (void)parse_csv_row(row, names, slot, out, "s", 2); },
                           {"s:2", "more fields"});
        continue;
      }
      if (f == "1.5\r" && at == 2) {  // a CRLF line's '\r' is not part of its last field
        EXPECT_EQ(parse_csv_row(row, names, slot, out, "s", 2), -1);
        EXPECT_EQ(got, 1.5);
        continue;
      }
      if (e == NumberError::none) {
        EXPECT_EQ(parse_csv_row(row, names, slot, out, "s", 2), -1) << where;
        EXPECT_EQ(std::memcmp(&got, &want, sizeof want), 0) << where << ": " << got;
        EXPECT_EQ(other, 8.0) << where;
      } else {
        expect_input_error([&] { (void)parse_csv_row(row, names, slot, out, "s", 2); },
                           {"s:2", "field '" + name + "'", number_rule(e, f)});
        if (e == NumberError::not_finite) {
          EXPECT_EQ(parse_csv_row(row, names, slot, out, "s", 2, true), at) << where;
        }
      }
    }
  }
  // A row cut short after a field that is read: the count of its fields.
  double out[2] = {-7, -7};
  expect_input_error([&] { (void)parse_csv_row("1.5", names, slot, out, "s", 3); },
                     {"s:3", "field 'a'", "row has 1 fields, header has 3"});
}

TEST(NumberPolicy, WriteCsvIsFormatCsvWrittenInPiecesAndRefusesNonFiniteFirst) {
  TempDir d;
  for (const std::size_t rows :
       {std::size_t{0}, std::size_t{1}, std::size_t{4096}, std::size_t{4097}, std::size_t{10001}}) {
    CsvTable t;
    t.comments = {"format: hosmo-log/1", "rows: " + std::to_string(rows)};
    t.time_decimals = 3;
    std::vector<double> time(rows), x(rows), y(rows);
    for (std::size_t r = 0; r < rows; ++r) {
      time[r] = 0.001 * static_cast<double>(r);
      x[r] = std::sin(0.37 * static_cast<double>(r)) * 1e3 / (1.0 + static_cast<double>(r));
      y[r] = static_cast<double>(r % 2);
    }
    t.add("t", time);
    t.add("x", x);
    t.add("alarm", y);
    const std::string p = d.file("w" + std::to_string(rows) + ".csv");
    write_csv(p, t);
    std::ifstream in(p, std::ios::binary);
    const std::string got((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(got, format_csv(t)) << rows << " rows";
  }
  // A NaN late in the table: nothing is written and the old file stays.
  CsvTable t;
  std::vector<double> x(9000, 1.0);
  x[8999] = std::nan("");
  t.add("t", std::vector<double>(9000, 0.0));
  t.add("x", x);
  const std::string p = d.write("old.csv", "old");
  try {
    write_csv(p, t);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("column 'x', data row 9000"), std::string::npos)
        << e.what();
  }
  std::ifstream in(p);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()),
            "old");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 6);  // the five tables and the old file: no temporary left behind
}

// --- the output-path policy ------------------------------------------------------
TEST(OutputPolicy, TempFileRemovedOnSignal) {
  const fs::path dir = fresh_dir("sig");
  const fs::path target = dir / "big.csv";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    hosmo::install_cleanup_handlers();
    hosmo::OutputFile f(target.string());
    f.write("partial");
    ::raise(SIGTERM);
    ::_exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir)) << "a temporary file was left behind";
  fs::remove_all(dir);
}

TEST(OutputPolicy, StaleTempOfAKilledRunIsRemoved) {
  const fs::path dir = fresh_dir("stale");
  // A pid that is not running: the largest pid_t the kernel never hands out here.
  const fs::path stale = dir / ".out.csv.tmp.2147483646";
  std::ofstream(stale) << "left by a killed run";
  hosmo::write_output((dir / "out.csv").string(), "ok\n");
  EXPECT_FALSE(fs::exists(stale));
  std::ifstream in(dir / "out.csv");
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "ok");
  fs::remove_all(dir);
}

TEST(OutputPolicy, DevicesAreWrittenInPlaceAndNeverReplaced) {
  hosmo::write_output("/dev/null", "nothing\n");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  const fs::path dir = fresh_dir("fifo");
  const fs::path fifo = dir / "f";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  std::string got;
  std::thread reader([&] {
    std::ifstream in(fifo);
    got.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  });
  hosmo::write_output(fifo.string(), "through the pipe\n");
  reader.join();
  EXPECT_EQ(got, "through the pipe\n");
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  fs::remove_all(dir);
}

TEST(OutputPolicy, PlanChecksEveryOutputAgainstEveryInput) {
  const fs::path dir = fresh_dir("plan");
  std::ofstream(dir / "in.csv") << "x";
  fs::create_directories(dir / "sub");
  fs::create_symlink(dir / "in.csv", dir / "link.csv");
  fs::create_hard_link(dir / "in.csv", dir / "hard.csv");
  auto refused = [&](const std::string& out, bool as_dir, const std::string& expect) {
    hosmo::OutputPlan p;
    p.input((dir / "in.csv").string());
    if (as_dir)
      p.output_dir(out, "--out");
    else
      p.output(out, "--out");
    expect_input_error([&] { p.check(); }, {expect});
  };
  refused((dir / "link.csv").string(), false, "would overwrite the input");
  refused((dir / "hard.csv").string(), false, "would overwrite the input");
  refused((dir / "sub" / ".." / "in.csv").string(), false, "would overwrite the input");
  refused(dir.string(), true, "lies inside this output folder");
  refused((dir / "sub").string(), false, "is a folder");
  refused((dir / "nope" / "x.csv").string(), false, "does not exist");
  refused("", false, "empty");
  {
    hosmo::OutputPlan p;
    p.output((dir / "a.csv").string(), "--out");
    p.output((dir / "sub" / ".." / "a.csv").string(), "--history");
    expect_input_error([&] { p.check(); }, {"collides with the output of --out"});
  }
  hosmo::OutputPlan ok;
  ok.input((dir / "in.csv").string());
  ok.output((dir / "out.csv").string(), "--out");
  ok.output("/dev/null", "--scores");
  ok.output_dir((dir / "report").string(), "--report");
  EXPECT_NO_THROW(ok.check());
  fs::remove_all(dir);
}

TEST(InputPolicy, FifosDevicesAndFoldersAreNamedBeforeOpen) {
  const fs::path dir = fresh_dir("inputs");
  ASSERT_EQ(::mkfifo((dir / "f").c_str(), 0644), 0);
  expect_input_error([&] { (void)hosmo::read_csv((dir / "f").string()); }, {"is a FIFO"});
  expect_input_error([&] { (void)hosmo::read_csv(dir.string()); }, {"is a folder"});
  expect_input_error([&] { (void)hosmo::read_csv("/dev/zero"); }, {"is a character device"});
  expect_input_error([&] { (void)hosmo::load_robot(dir.string()); }, {"is a folder"});
  fs::remove_all(dir);
}

TEST(InputPolicy, AWholeTextFileIsReadInFullOrRefusedWithTheSystemsReason) {
  const fs::path dir = fresh_dir("whole");
  std::string bytes;
  for (int i = 0; i < 200000; ++i) bytes.push_back(static_cast<char>((i * 7919) % 256));
  {
    std::ofstream out(dir / "big.bin", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  EXPECT_EQ(hosmo::read_input_file((dir / "big.bin").string()), bytes);  // past one 64 KiB read
  std::ofstream(dir / "empty.txt").close();
  EXPECT_EQ(hosmo::read_input_file((dir / "empty.txt").string()), "");
  ASSERT_EQ(::mkfifo((dir / "f").c_str(), 0644), 0);
  expect_input_error([&] { (void)hosmo::read_input_file((dir / "f").string()); }, {"is a FIFO"});
  expect_input_error([&] { (void)hosmo::read_input_file(dir.string()); }, {"is a folder"});
  expect_input_error([&] { (void)hosmo::read_input_file((dir / "none").string()); },
                     {"none", "no such file"});
  expect_input_error([&] { (void)hosmo::read_input_file("-"); }, {"standard input"});
  // A regular file whose read fails: /proc/self/mem at offset 0 (unmapped).
  expect_input_error([&] { (void)hosmo::read_input_file("/proc/self/mem"); },
                     {"/proc/self/mem", "cannot read the file: Input/output error"});
  // A file past the limit is refused from its size, before any read (a
  // sparse 300 MiB file: nothing is allocated).
  {
    const int fd = ::open((dir / "huge.yaml").c_str(), O_WRONLY | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::ftruncate(fd, off_t{300} << 20), 0);
    ::close(fd);
  }
  expect_input_error([&] { (void)hosmo::read_input_file((dir / "huge.yaml").string()); },
                     {"huge.yaml", "larger than 256 MiB"});
  expect_input_error([&] { (void)hosmo::load_robot((dir / "huge.yaml").string()); },
                     {"huge.yaml", "larger than 256 MiB"});
  // The digest that outputs record of their inputs: of the whole file or none.
  expect_input_error([&] { (void)hosmo::sha256_file("/proc/self/mem"); },
                     {"/proc/self/mem", "cannot read the file"});
  EXPECT_EQ(hosmo::sha256_file((dir / "empty.txt").string()),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  fs::remove_all(dir);
}

TEST(Numbers, StampsOnAGridAtItsResolutionAndMeasuredStampsInFull) {
  EXPECT_EQ(grid_decimals(0.001), 3);
  EXPECT_EQ(grid_decimals(0.002), 3);
  EXPECT_EQ(grid_decimals(0.0005), 4);
  EXPECT_EQ(grid_decimals(1.0), 0);
  EXPECT_EQ(grid_decimals(0.25), 2);
  EXPECT_EQ(grid_decimals(1.0 / 3.0), 9);  // no finite decimal grid
  // k·h is not the double nearest k/1000: shortest round trip shows it.
  const double t = 43 * 0.001;
  ASSERT_NE(format_number(t), "0.043");
  std::string s;
  append_stamp(s, t, grid_decimals(0.001));
  EXPECT_EQ(s, "0.043");
  for (long k = 0; k <= 20000; ++k) {  // every stamp of 20 s at 1 kHz
    std::string o;
    append_stamp(o, static_cast<double>(k) * 0.001, 3);
    EXPECT_EQ(std::stod(o), std::stod(std::to_string(k) + "e-3")) << o;
    if (o.find('.') != std::string::npos) {
      EXPECT_NE(o.back(), '0') << o;
    }
  }
  s.clear();
  append_stamp(s, 6.0, 3);
  EXPECT_EQ(s, "6");
  s.clear();
  append_stamp(s, -0.0, 3);
  EXPECT_EQ(s, "0");
  // A measured stamp off the grid keeps every digit: nothing is lost.
  const double jittered = 0.0008953685040946069;
  s.clear();
  append_stamp(s, jittered, 3);
  EXPECT_EQ(s, format_number(jittered));
  EXPECT_EQ(std::stod(s), jittered);
}

TEST(Numbers, TablesShowTheDigitsTheDeviationSupports) {
  Rounded r = round_to_deviation(12.34567, 0.0123);
  EXPECT_EQ(r.value, "12.346");
  EXPECT_EQ(r.deviation, "0.012");
  r = round_to_deviation(0.546829, 0.0157);
  EXPECT_EQ(r.value, "0.547");
  EXPECT_EQ(r.deviation, "0.016");
  r = round_to_deviation(87908.4, 2440);
  EXPECT_EQ(r.value, "87900");
  EXPECT_EQ(r.deviation, "2400");
  r = round_to_deviation(-0.00012, 0.05);  // a value below its deviation's place
  EXPECT_EQ(r.value, "0.000");
  EXPECT_EQ(r.deviation, "0.050");
  EXPECT_EQ(format_significant(0.000348939347228), "0.000349");
}

TEST(Json, KeysInOrderNumbersExactNullForWhatDoesNotExist) {
  Json j;
  j.begin_object()
      .string("format", "x/1")
      .number("onset_s", 3.0)
      .number("delay_s", std::numeric_limits<double>::quiet_NaN())
      .number("tiny", 1e-300)
      .numbers("v", {0.1, 2})
      .begin_array("events")
      .begin_object()
      .integer("joint", 1)
      .boolean("ok", true)
      .end_object()
      .end_array()
      .string("path", "a\"b\\c\n")
      .end_object();
  EXPECT_EQ(j.text(),
            "{\"format\": \"x/1\", \"onset_s\": 3, \"delay_s\": null, \"tiny\": 1e-300, "
            "\"v\": [0.1, 2], \"events\": [{\"joint\": 1, \"ok\": true}], "
            "\"path\": \"a\\\"b\\\\c\\n\"}");
}
