/// @file
/// Property test of the whole command line: random small mutations of valid
/// inputs (lines, fields, numbers, keys) through every verb, in-process.
///
/// For every case: the exit code is 0 or 2 (or 1 with a message saying the
/// computation diverged or refused a non-finite value), never a signal; no
/// input file changes; an output exists exactly when the run succeeded, and
/// it holds no NaN or infinity.  The seed is printed; a failing case is
/// replayed alone with HOSMO_PROPERTY_SEED=S HOSMO_PROPERTY_CASE=K.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

namespace fs = std::filesystem;

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void spit(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

/// Runs `hosmo ARGS` in-process with stdout and stderr captured.
struct Captured {
  int code;
  std::string output;
};

Captured run_cli(const std::vector<std::string>& args, const fs::path& capture) {
  std::vector<std::string> storage = {"hosmo"};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  std::cout.flush();
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  const int fd = ::open(capture.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(fd, 1);
  ::dup2(fd, 2);
  ::close(fd);
  const int code = hosmo::cli::run_main(static_cast<int>(storage.size()), argv.data());
  std::fflush(stdout);
  std::fflush(stderr);
  std::cout.flush();
  std::cerr.flush();
  ::dup2(saved_out, 1);
  ::dup2(saved_err, 2);
  ::close(saved_out);
  ::close(saved_err);
  return {code, slurp(capture)};
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> v;
  std::size_t p = 0;
  while (p < s.size()) {
    std::size_t e = s.find('\n', p);
    if (e == std::string::npos) e = s.size();
    v.push_back(s.substr(p, e - p));
    p = e + 1;
  }
  return v;
}

std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

/// Small random edits of a text file: lines, fields, numbers and keys.
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string mutate(const std::string& text) {
    std::vector<std::string> lines = split_lines(text);
    const int edits = 1 + pick(3);
    for (int e = 0; e < edits && !lines.empty(); ++e) {
      const std::size_t i = static_cast<std::size_t>(pick(static_cast<int>(lines.size())));
      switch (pick(12)) {
        case 0:  // delete a line
          lines.erase(lines.begin() + static_cast<long>(i));
          break;
        case 1:  // duplicate a line (a repeated row, a duplicate key)
          lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
          break;
        case 2: {  // swap two lines (time order, key order)
          const std::size_t j = static_cast<std::size_t>(pick(static_cast<int>(lines.size())));
          std::swap(lines[i], lines[j]);
          break;
        }
        case 3:  // truncate a line
          lines[i] = lines[i].substr(0, static_cast<std::size_t>(pick(static_cast<int>(lines[i].size()) + 1)));
          break;
        case 4:
        case 5:
        case 6:  // replace a number by a hostile token
          replace_number(lines[i], token());
          break;
        case 7:
        case 8: {  // scale a number
          static const char* scales[] = {"1e3", "-1", "1e-3", "1e6", "0", "2"};
          scale_number(lines[i], scales[pick(6)]);
          break;
        }
        case 9:  // rename a key (YAML) or a column (CSV header)
          rename_word(lines[i]);
          break;
        case 10:  // a stray character
          lines[i].insert(static_cast<std::size_t>(pick(static_cast<int>(lines[i].size()) + 1)), 1,
                          ",:[]{}#-\t\"'\r"[pick(13)]);
          break;
        default:  // drop a field of a CSV row or a list
          drop_field(lines[i]);
          break;
      }
    }
    std::string out = join_lines(lines);
    if (pick(20) == 0 && !out.empty()) out.resize(static_cast<std::size_t>(pick(static_cast<int>(out.size()))));
    return out;
  }

  int pick(int n) { return n <= 0 ? 0 : std::uniform_int_distribution<int>(0, n - 1)(rng_); }

 private:
  std::string token() {
    static const char* t[] = {"nan", "-nan", "inf", "-inf", "1e999", "-1e999", "1e308", "-1e308",
                              "1e-320", "0", "-0", "", "abc", "0x10", "1e", "9223372036854775808",
                              "-1", "1e9", "3.5", "true", "[1, 2]", "~", "1_000", ".5"};
    return t[pick(static_cast<int>(sizeof t / sizeof t[0]))];
  }
  // Byte ranges of numbers in a line.
  static std::vector<std::pair<std::size_t, std::size_t>> numbers(const std::string& l) {
    std::vector<std::pair<std::size_t, std::size_t>> v;
    std::size_t i = 0;
    while (i < l.size()) {
      if (std::isdigit(static_cast<unsigned char>(l[i])) ||
          ((l[i] == '-' || l[i] == '.') && i + 1 < l.size() &&
           std::isdigit(static_cast<unsigned char>(l[i + 1])))) {
        std::size_t j = i + 1;
        while (j < l.size() && (std::isdigit(static_cast<unsigned char>(l[j])) || l[j] == '.' ||
                                l[j] == 'e' || l[j] == 'E' ||
                                ((l[j] == '-' || l[j] == '+') && (l[j - 1] == 'e' || l[j - 1] == 'E'))))
          ++j;
        v.emplace_back(i, j - i);
        i = j;
      } else {
        ++i;
      }
    }
    return v;
  }
  void replace_number(std::string& l, const std::string& with) {
    const auto v = numbers(l);
    if (v.empty()) return;
    const auto [a, n] = v[static_cast<std::size_t>(pick(static_cast<int>(v.size())))];
    l.replace(a, n, with);
  }
  void scale_number(std::string& l, const std::string& factor) {
    const auto v = numbers(l);
    if (v.empty()) return;
    const auto [a, n] = v[static_cast<std::size_t>(pick(static_cast<int>(v.size())))];
    const double x = std::strtod(l.substr(a, n).c_str(), nullptr) * std::strtod(factor.c_str(), nullptr);
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x);
    l.replace(a, n, b);
  }
  void rename_word(std::string& l) {
    std::size_t a = 0;
    while (a < l.size() && !std::isalpha(static_cast<unsigned char>(l[a]))) ++a;
    if (a == l.size()) return;
    l.insert(a + 1, "x");
  }
  void drop_field(std::string& l) {
    const std::size_t c = l.find(',');
    if (c == std::string::npos) return;
    const std::size_t d = l.find(',', c + 1);
    l.erase(c, (d == std::string::npos ? l.size() : d) - c);
  }
  std::mt19937_64 rng_;
};

/// The line holding a NaN or infinity field (a CSV field or a YAML scalar
/// that reads as one), or "" when none.
std::string non_finite_line(const std::string& s) {
  for (const std::string& line : split_lines(s)) {
    std::string tok;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      const char c = i < line.size() ? line[i] : ',';
      if (c == ',' || c == '[' || c == ']' || c == ' ' || c == ':' || c == '\t' || c == '"') {
        std::string t;
        for (char x : tok) t += static_cast<char>(std::tolower(static_cast<unsigned char>(x)));
        if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.erase(0, 1);
        if (!t.empty() && t[0] == '.') t.erase(0, 1);
        if (t == "nan" || t == "inf" || t == "infinity") return line;
        tok.clear();
      } else {
        tok += c;
      }
    }
  }
  return "";
}

struct Fixture {
  fs::path dir;
  std::string robot, log, model, observer, diag, scenario, set;
};

Fixture make_fixture() {
  Fixture f;
  f.dir = fs::temp_directory_path() /
          ("hosmo_property_" + std::to_string(::getpid()) + "_" +
           std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->value_param());
  fs::remove_all(f.dir);
  fs::create_directories(f.dir);
  const fs::path cap = f.dir / "capture.txt";
  f.robot = (f.dir / "robot.yaml").string();
  fs::copy_file(config("configs/robots/comau_smart3.yaml"), f.robot);
  {
    // 2.5 s of the paper's run: enough samples for the identification filter.
    const auto lines = split_lines(slurp(config("datasets/comau/paper_exp.csv")));
    std::vector<std::string> head;
    for (std::size_t i = 0; i < lines.size() && i < 2507; ++i) head.push_back(lines[i]);
    f.log = (f.dir / "log.csv").string();
    spit(f.log, join_lines(head));
  }
  f.model = (f.dir / "model.yaml").string();
  EXPECT_EQ(run_cli({"identify", "-q", "--robot", f.robot, "--out", f.model,
                     config("datasets/comau/excitation.csv")},
                    cap)
                .code,
            0);
  f.observer = (f.dir / "observer.yaml").string();
  EXPECT_EQ(run_cli({"export", "-q", "--model", f.model, "--out", f.observer}, cap).code, 0);
  f.diag = (f.dir / "diag.csv").string();
  EXPECT_EQ(run_cli({"observe", "-q", "--config", f.observer, "--out", f.diag, f.log}, cap).code, 0);
  {
    std::string s = slurp(config("tests/data/tune_short.yaml"));
    s.replace(s.find("../../configs/robots/"), 21, config("configs/robots/"));
    f.scenario = (f.dir / "scenario.yaml").string();
    std::string sim = s;
    sim.replace(sim.find("duration: 3"), 11, "duration: 0.05");
    spit(f.scenario, sim);
    spit(f.dir / "tune_short.yaml", s);
  }
  {
    std::string s = slurp(config("tests/data/tuning_small.yaml"));
    f.set = (f.dir / "set.yaml").string();
    spit(f.set, s);
  }
  return f;
}

std::map<std::string, std::string> digest(const Fixture& f) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(f.dir)) {
    const std::string name = e.path().filename().string();
    if (name == "capture.txt" || name.rfind("mut", 0) == 0 || name.rfind("out", 0) == 0) continue;
    m[name] = slurp(e.path());
  }
  return m;
}

}  // namespace

/// Four shards of 2 500 cases each (10 000 in all), so that ctest runs them
/// in parallel; case k belongs to shard k mod 4.
class Property : public ::testing::TestWithParam<int> {};

TEST_P(Property, RandomMutationsThroughEveryVerb) {
  const int shard = GetParam();
  const Fixture f = make_fixture();
  ASSERT_FALSE(::testing::Test::HasFailure());
  const char* env_seed = std::getenv("HOSMO_PROPERTY_SEED");
  const char* env_case = std::getenv("HOSMO_PROPERTY_CASE");
  const std::uint64_t seed = env_seed ? std::strtoull(env_seed, nullptr, 10) : 20261214;
  const long only = env_case ? std::strtol(env_case, nullptr, 10) : -1;
  const long cases = 10000;
  std::fprintf(stderr,
               "property: seed %llu, shard %d of cases 0..%ld (replay one: "
               "HOSMO_PROPERTY_SEED=%llu HOSMO_PROPERTY_CASE=K)\n",
               static_cast<unsigned long long>(seed), shard, cases - 1,
               static_cast<unsigned long long>(seed));
  const auto inputs_before = digest(f);
  const fs::path cap = f.dir / "capture.txt";
  const std::string out = (f.dir / "out.file").string();
  const std::string out_dir = (f.dir / "out_report").string();
  std::map<std::string, std::array<long, 3>> tally;  // verb -> exits 0, 1, 2
  std::map<std::string, double> seconds;
  for (long k = 0; k < cases; ++k) {
    if (only >= 0 ? k != only : k % 4 != shard) continue;
    Mutator mu(seed * 1000003ULL + static_cast<std::uint64_t>(k));
    // Which verb and which of its inputs is mutated (heavy verbs are rarer).
    const int r = mu.pick(1000);
    std::vector<std::string> args;
    auto mutated = [&](const std::string& src, const char* ext) {
      const std::string p = (f.dir / (std::string("mut.") + ext)).string();
      spit(p, mu.mutate(slurp(src)));
      return p;
    };
    std::string verb;
    bool writes_dir = false, writes_file = true;
    if (r < 120) {
      verb = "simulate";
      args = {"simulate", mutated(f.scenario, "yaml"), "--out", out};
    } else if (r < 260) {
      verb = "identify";
      const bool robot = mu.pick(3) == 0;
      args = {"identify", "-q", "--robot", robot ? mutated(f.robot, "yaml") : f.robot, "--out", out,
              robot ? f.log : mutated(f.log, "csv")};
    } else if (r < 380) {
      verb = "predict";
      const bool model = mu.pick(2) == 0;
      args = {"predict", "-q", "--model", model ? mutated(f.model, "yaml") : f.model, "--out", out,
              model ? f.log : mutated(f.log, "csv")};
    } else if (r < 500) {
      verb = "export";
      const bool model = mu.pick(2) == 0;
      args = {"export", "-q", "--model", model ? mutated(f.model, "yaml") : f.model, "--out", out,
              "--calibrate", model ? f.log : mutated(f.log, "csv")};
    } else if (r < 720) {
      verb = "observe";
      const bool cfg = mu.pick(2) == 0;
      args = {"observe", "-q", "--config", cfg ? mutated(f.observer, "yaml") : f.observer, "--out",
              out, cfg ? f.log : mutated(f.log, "csv")};
    } else if (r < 880) {
      verb = "evaluate";
      writes_file = false;
      const bool diag = mu.pick(2) == 0;
      args = {"evaluate", "--json", "--diag", diag ? mutated(f.diag, "csv") : f.diag, "--truth",
              diag ? f.log : mutated(f.log, "csv")};
    } else if (r < 970) {
      verb = "report";
      writes_dir = true;
      writes_file = false;
      const int which = mu.pick(3);
      args = {"report", "-q", "--no-plots", "--out", out_dir, "--diag",
              which == 0 ? mutated(f.diag, "csv") : f.diag, "--truth",
              which == 1 ? mutated(f.log, "csv") : f.log, "--model",
              which == 2 ? mutated(f.model, "yaml") : f.model};
    } else if (r < 990) {
      verb = "excite";
      args = {"excite", "-q", "--robot", mutated(f.robot, "yaml"), "--out", out, "--harmonics",
              "2", "--max-evals", "20"};
    } else {
      verb = "tune";
      // The mutated set sits beside tune_short.yaml, which it names.
      args = {"tune", "-q", "--model", f.model, "--scenarios", mutated(f.set, "yaml"), "--out", out,
              "--max-evals", "2", "--threads", "1"};
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Captured c = run_cli(args, cap);
    seconds[verb] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string cmd;
    for (const auto& a : args) cmd += a + " ";
    const std::string where = "case " + std::to_string(k) + " (HOSMO_PROPERTY_SEED=" +
                              std::to_string(seed) + " HOSMO_PROPERTY_CASE=" + std::to_string(k) +
                              "): hosmo " + cmd + "\n" + c.output.substr(0, 600);
    const bool known_failure = c.code == 1 && (c.output.find("diverged") != std::string::npos ||
                                                c.output.find("non-finite") != std::string::npos);
    EXPECT_TRUE(c.code == 0 || c.code == 2 || known_failure) << where;
    if (c.code != 0) {
      EXPECT_NE(c.output.find("hosmo"), std::string::npos) << "no message: " << where;
    }
    tally[verb][c.code == 0 ? 0 : c.code == 1 ? 1 : 2]++;
    if (writes_file) {
      EXPECT_EQ(fs::exists(out), c.code == 0) << where;
      if (fs::exists(out)) {
        EXPECT_EQ(non_finite_line(slurp(out)), "") << where;
      }
    }
    if (verb == "evaluate" && c.code == 0) {
      EXPECT_EQ(non_finite_line(c.output), "") << where;
    }
    if (writes_dir) {
      EXPECT_EQ(fs::exists(out_dir), c.code == 0) << where;
      if (fs::exists(out_dir)) {
        EXPECT_EQ(non_finite_line(slurp(fs::path(out_dir) / "index.html")), "") << where;
      }
    }
    fs::remove(out);
    fs::remove_all(out_dir);
    if (::testing::Test::HasFailure()) break;  // the first failing case is the useful one
  }
  EXPECT_TRUE(digest(f) == inputs_before) << "an input changed";
  for (const auto& e : fs::directory_iterator(f.dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  for (const auto& [verb, t] : tally)
    std::fprintf(stderr, "property: %-9s exit 0: %5ld, exit 1: %4ld, exit 2: %5ld, %.1f s\n",
                 verb.c_str(), t[0], t[1], t[2], seconds[verb]);
  if (only < 0) fs::remove_all(f.dir);  // a replayed case keeps its files to look at
}

INSTANTIATE_TEST_SUITE_P(Shards, Property, ::testing::Values(0, 1, 2, 3));
