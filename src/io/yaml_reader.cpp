/// @file
/// Strict YAML map reading (see yaml_reader.hpp).
#include "yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "hosmo/core/number.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/output.hpp"

namespace hosmo::detail {

YamlMap::YamlMap(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap())
    throw InputError::at(file_, node_.Mark().line + 1, path_.empty() ? "<top>" : path_,
                         "expected a mapping of keys to values");
}

bool YamlMap::has(const std::string& key) const { return bool(node_[key]); }

long YamlMap::line_of(const std::string& key) const {
  const YAML::Node n = node_[key];
  return n ? n.Mark().line + 1 : line();
}

long YamlMap::line_of_path(const std::string& dotted) const {
  YAML::Node node = node_;
  long line = this->line();
  std::size_t p = 0;
  while (node && node.IsMap() && p <= dotted.size()) {
    const std::size_t q = std::min(dotted.find('.', p), dotted.size());
    const YAML::Node next = node[dotted.substr(p, q - p)];
    if (!next) break;
    node = next;
    line = node.Mark().line + 1;
    p = q + 1;
  }
  return line;
}

InputError YamlMap::error(const std::string& key, const std::string& rule) const {
  return InputError::at(file_, line_of(key), field(key), rule);
}

YAML::Node YamlMap::get(const std::string& key) {
  used_.insert(key);
  return node_[key];
}

YAML::Node YamlMap::raw(const std::string& key) {
  YAML::Node n = get(key);
  if (!n) throw error(key, "required key is missing");
  return n;
}

namespace {
double to_number(const YamlMap& m, const std::string& key, const YAML::Node& n) {
  if (!n.IsScalar()) throw m.error(key, "expected a number");
  double v = 0.0;
  const std::string& text = n.Scalar();
  NumberError e = parse_number(text, v);
  if (e == NumberError::not_a_number) {
    // YAML spellings the CSV policy does not know (.5e3 is fine for both; 0x1p3, .inf ...).
    try {
      v = n.as<double>();
      e = std::isfinite(v) ? NumberError::none : NumberError::not_finite;
    } catch (const YAML::Exception&) {
    }
  }
  if (e != NumberError::none)
    throw InputError::at(m.file(), n.Mark().line + 1, m.field(key), number_rule(e, text));
  return v;
}
}  // namespace

double YamlMap::number(const std::string& key) { return to_number(*this, key, raw(key)); }

double YamlMap::number(const std::string& key, double fallback) {
  const YAML::Node n = get(key);
  return n ? to_number(*this, key, n) : fallback;
}

namespace {
/// A YAML integer: decimal digits with one optional sign (parse_integer),
/// so "010" is ten, as in YAML 1.2's core schema and as the real-valued
/// fields read it.  (yaml-cpp's own conversion read "010" as octal 8, "0x10"
/// as 16, and refused "08".)  Empty when `text` is one, else why not.
std::string read_integer(const std::string& text, long& v) {
  long long x = 0;
  const NumberError e = parse_integer(text, x);
  if (e == NumberError::out_of_range)
    return "'" + text + "' is past the range of a whole number (|x| < 9.2e18)";
  if (e != NumberError::none) return "'" + text + "' is not an integer (decimal digits, like 12)";
  v = static_cast<long>(x);
  return {};
}
}  // namespace

long YamlMap::integer(const std::string& key) {
  const YAML::Node n = raw(key);
  if (!n.IsScalar()) throw error(key, "expected an integer");
  long v = 0;
  const std::string why = read_integer(n.Scalar(), v);
  if (!why.empty()) throw error(key, why);
  return v;
}

long YamlMap::integer(const std::string& key, long fallback) {
  return has(key) ? integer(key) : (used_.insert(key), fallback);
}

namespace {
int narrow(const YamlMap& m, const std::string& key, long v) {
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw m.error(key, std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}
}  // namespace

int YamlMap::small_integer(const std::string& key) { return narrow(*this, key, integer(key)); }

int YamlMap::small_integer(const std::string& key, int fallback) {
  return narrow(*this, key, integer(key, fallback));
}

bool YamlMap::boolean(const std::string& key, bool fallback) {
  const YAML::Node n = get(key);
  if (!n) return fallback;
  if (!n.IsScalar()) throw error(key, "expected true or false");
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw error(key, "'" + n.Scalar() + "' is not true or false");
  }
}

std::string YamlMap::string(const std::string& key) {
  const YAML::Node n = raw(key);
  if (!n.IsScalar()) throw error(key, "expected a string");
  return n.Scalar();
}

std::string YamlMap::string(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : (used_.insert(key), fallback);
}

std::vector<double> YamlMap::numbers(const std::string& key) {
  const YAML::Node n = raw(key);
  if (!n.IsSequence()) throw error(key, "expected a list of numbers, like [1, 2, 3]");
  std::vector<double> v;
  for (const auto& e : n) v.push_back(to_number(*this, key, e));
  return v;
}

std::vector<long> YamlMap::integers(const std::string& key, const std::string& rule) {
  const YAML::Node n = raw(key);
  if (!n.IsSequence()) throw error(key, rule + " (a list, like [1, 2])");
  std::vector<long> v;
  for (const auto& e : n) {
    if (!e.IsScalar()) throw error(key, rule + " (a list, like [1, 2])");
    long x = 0;
    const std::string why = read_integer(e.Scalar(), x);
    if (!why.empty()) throw error(key, rule + ": " + why);
    v.push_back(x);
  }
  return v;
}

std::vector<std::string> YamlMap::strings(const std::string& key) {
  const YAML::Node n = raw(key);
  if (!n.IsSequence()) throw error(key, "expected a list of strings");
  std::vector<std::string> v;
  for (const auto& e : n) {
    if (!e.IsScalar()) throw error(key, "expected a list of strings");
    v.push_back(e.Scalar());
  }
  return v;
}

std::vector<std::string> YamlMap::strings(const std::string& key,
                                          std::vector<std::string> fallback) {
  return has(key) ? strings(key) : (used_.insert(key), fallback);
}

std::vector<std::vector<double>> YamlMap::matrix(const std::string& key) {
  const YAML::Node n = raw(key);
  if (!n.IsSequence()) throw error(key, "expected a list of rows, like [[1, 2], [3, 4]]");
  std::vector<std::vector<double>> rows;
  for (const auto& r : n) {
    if (!r.IsSequence()) throw error(key, "expected a list of rows, like [[1, 2], [3, 4]]");
    std::vector<double> row;
    for (const auto& e : r) row.push_back(to_number(*this, key, e));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string YamlMap::one_of(const std::string& key, const std::vector<Choice>& choices) {
  const std::string v = string(key, choices.front().value);
  std::string list;
  for (const Choice& c : choices) {
    if (v == c.value) return v;
    list += std::string(list.empty() ? "" : " or ") + "'" + c.value + "' (" + c.meaning + ")";
  }
  throw error(key, "must be " + list + ", got '" + v + "'");
}

YamlMap YamlMap::map(const std::string& key) { return YamlMap(raw(key), file_, field(key)); }

std::vector<YamlMap> YamlMap::maps(const std::string& key) {
  const YAML::Node n = raw(key);
  if (!n.IsSequence()) throw error(key, "expected a list of mappings");
  std::vector<YamlMap> v;
  std::size_t i = 0;
  for (const auto& e : n) v.emplace_back(e, file_, field(key) + "[" + std::to_string(i++) + "]");
  return v;
}

void YamlMap::finish() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (!used_.count(k))
      throw InputError::at(file_, kv.first.Mark().line + 1, field(k),
                           "unknown key (misspelled, or not valid here)");
  }
}

namespace {
// yaml-cpp keeps both entries of a repeated key and finds the first: refuse
// a repeated key anywhere in the document, naming both lines.  Aliases are
// walked as what they stand for, so a few nested aliases can stand for
// 10⁹ nodes (a "billion laughs" file of 300 bytes): `budget` counts the
// nodes walked, and running out of it is an error, not an endless walk.
constexpr long kAliasNodeSlack = 100000;

void check_duplicate_keys(const YAML::Node& n, const std::string& path, const std::string& at,
                          long& budget, int depth = 0) {
  // An alias inside its own anchor ('&a [*a]') is a cycle: without a bound
  // the walk overflowed the stack before the node budget ran out.
  if (depth > 200)
    throw InputError::at(path, n.Mark().line + 1, at,
                         "nested more than 200 levels deep (an alias '*name' inside its own "
                         "anchor's value?): write the values out");
  if (--budget < 0)
    throw InputError::at(path, n.Mark().line + 1, at,
                         "its aliases ('*name') expand the document past its size in bytes plus " +
                             std::to_string(kAliasNodeSlack) +
                             " nodes: write the values out, or nest fewer aliases");
  if (n.IsMap()) {
    std::vector<std::pair<std::string, long>> seen;
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<complex key>");
      const long line = kv.first.Mark().line + 1;
      for (const auto& [name, first] : seen)
        if (name == k)
          throw InputError::at(path, line, at.empty() ? k : at + "." + k,
                               "duplicate key (first given at line " + std::to_string(first) +
                                   "; give each key once)");
      seen.emplace_back(k, line);
      check_duplicate_keys(kv.second, path, at.empty() ? k : at + "." + k, budget, depth + 1);
    }
  } else if (n.IsSequence()) {
    std::size_t i = 0;
    for (const auto& e : n)
      check_duplicate_keys(e, path, at + "[" + std::to_string(i++) + "]", budget, depth + 1);
  }
}
}  // namespace

namespace {
/// Records the first node of a document (a null one, an empty document,
/// is not content).
class FirstContent : public YAML::EventHandler {
 public:
  long line = 0;  ///< 1-based; 0 for none
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { note(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    note(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    note(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    note(m);
  }
  void OnMapEnd() override {}

 private:
  void note(const YAML::Mark& m) {
    if (line == 0) line = m.line + 1;
  }
};

/// The line of the second document's first node, 0 when there is none.
long second_document_line(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  FirstContent first, second;
  if (!parser.HandleNextDocument(first)) return 0;
  if (!parser.HandleNextDocument(second)) return 0;
  return second.line;
}
}  // namespace

YamlMap load_yaml_file(const std::string& path) {
  std::string text = read_input_file(path);
  if (text.find('\0') != std::string::npos)
    throw InputError::at(path, 0, "", "binary data: this is not a YAML text file");
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
    text.erase(0, 3);  // a UTF-8 byte-order mark is accepted and skipped
  YAML::Node root;
  try {
    root = YAML::Load(text);
    // A document after the first would be ignored in silence, with the
    // settings a user put in it.  Not by YAML::LoadAll: on some malformed
    // input yaml-cpp 0.7 finds empty documents without end there (the
    // fuzzer found one in 100 bytes); here at most two are parsed.
    if (const long line = second_document_line(text); line > 0)
      throw InputError::at(path, line, "",
                           "a second YAML document (after '---'): a hosmo file is one "
                           "document; join them or remove the '---'");
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp stops at its depth limit (500 levels in 0.7) with "bad file".
    throw InputError::at(path, e.mark.line + 1, "",
                         "nested " + std::to_string(e.depth()) +
                             " levels deep, past yaml-cpp's limit: a hosmo file needs a few");
  } catch (const YAML::Exception& e) {
    throw InputError::at(path, e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
  if (!root || root.IsNull())
    throw InputError::at(path, 0, "", "the file is empty (no YAML mapping in it)");
  // Without aliases a node takes at least one byte of text (a value and
  // its separator), so this budget only stops a document of many aliases.
  long budget = static_cast<long>(text.size()) + kAliasNodeSlack;
  check_duplicate_keys(root, path, "", budget);
  return YamlMap(root, path, "");
}

Eigen::VectorXd sized(YamlMap& m, const std::string& key, long n) {
  const auto v = m.numbers(key);
  if (static_cast<long>(v.size()) != n)
    throw m.error(key, "expected " + std::to_string(n) + " values (one per joint), got " +
                           std::to_string(v.size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

Eigen::VectorXd sized(YamlMap& m, const std::string& key, long n, double fallback) {
  if (!m.has(key)) {
    (void)m.node();
    m.number(key, 0.0);  // mark as read
    return Eigen::VectorXd::Constant(n, fallback);
  }
  return sized(m, key, n);
}

Eigen::VectorXd coulomb_amplitudes(YamlMap& m, const std::string& key, long n, double fallback,
                                   const Eigen::VectorXd& torque_limits) {
  const Eigen::VectorXd c = sized(m, key, n, fallback);
  for (long i = 0; i < n; ++i) {
    const std::string joint = "joint " + std::to_string(i + 1) + "'s ";
    if (!(c(i) >= 0 && c(i) <= 1e7))
      throw m.error(key, joint + format_number(c(i)) + " N·m is outside [0, 1e7] N·m");
    if (torque_limits.size() == n && c(i) > torque_limits(i))
      throw m.error(key, joint + format_number(c(i)) + " N·m is above its torque limit of " +
                             format_number(torque_limits(i)) +
                             " N·m (the robot file's torque_limits): the joint could not move");
  }
  return c;
}

std::string resolve_relative(const std::string& base_file, const std::string& rel) {
  namespace fs = std::filesystem;
  const fs::path p(rel);
  if (p.is_absolute()) return rel;
  return (fs::path(base_file).parent_path() / p).lexically_normal().string();
}

std::string referenced_file(YamlMap& m, const std::string& key) {
  return referenced_file(m, key, m.string(key));
}

std::string referenced_file(YamlMap& m, const std::string& key, const std::string& rel) {
  const std::string file = resolve_relative(m.file(), rel);
  try {
    check_input_file(file, /*allow_stdin=*/false);
  } catch (const InputError& e) {
    throw m.error(key, std::string(e.what()) + " (a path relative to this file's folder)");
  }
  return file;
}

FaultSpec::Kind fault_kind(YamlMap& m, bool allow_stuck) {
  using K = FaultSpec::Kind;
  const std::string kind = m.string("kind");
  if (kind == "abrupt") return K::abrupt;
  if (kind == "sinusoidal") return K::sinusoidal;
  if (kind == "ramp") return K::ramp;
  if (kind == "intermittent") return K::intermittent;
  if (kind == "loss_of_effectiveness") return K::loss_of_effectiveness;
  if (kind == "stuck" && allow_stuck) return K::stuck;
  throw m.error("kind", "unknown fault kind '" + kind +
                            "' (valid: abrupt, sinusoidal, ramp, intermittent, "
                            "loss_of_effectiveness" +
                            (allow_stuck ? ", stuck)" : ")"));
}

}  // namespace hosmo::detail

namespace hosmo::detail {

void fault_shape(YamlMap& m, FaultSpec::Kind kind, double& frequency, double& phase,
                 double& ramp_time, double& period, double& duty) {
  using K = FaultSpec::Kind;
  if (kind == K::sinusoidal) {
    frequency = m.number("frequency");
    if (!(frequency > 0)) throw m.error("frequency", "must be positive (Hz)");
    phase = m.number("phase", 0.0);
  }
  if (kind == K::ramp) {
    ramp_time = m.number("ramp_time");
    if (!(ramp_time > 0)) throw m.error("ramp_time", "must be positive (s)");
  }
  if (kind == K::intermittent) {
    period = m.number("period");
    duty = m.number("duty", 0.5);
    if (!(period > 0)) throw m.error("period", "must be positive (s)");
    if (!(duty > 0 && duty <= 1)) throw m.error("duty", "must be in (0, 1]");
  }
}

}  // namespace hosmo::detail
