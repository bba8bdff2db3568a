/// @file
/// `hosmo-model/1` reader and writer.
#include "hosmo/io/model.hpp"
#include "hosmo/io/output.hpp"

#include <openssl/evp.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include <fstream>
#include <iomanip>
#include <sstream>

#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/core/spatial_model.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/robot.hpp"
#include "yaml_reader.hpp"

namespace hosmo {

namespace {
std::string hex_digest(EVP_MD_CTX* ctx) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_DigestFinal_ex(ctx, md, &len);
  EVP_MD_CTX_free(ctx);
  std::ostringstream os;
  for (unsigned int i = 0; i < len; ++i)
    os << std::hex << std::setw(2) << std::setfill('0') << int(md[i]);
  return os.str();
}
}  // namespace

std::string sha256_file(const std::string& path) {
  if (path == "-") return "stdin";
  check_input_file(path, false);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError::at(path, 0, "", "cannot open the file for reading");
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    EVP_DigestUpdate(ctx, buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) {  // a read that failed, not the end: no digest of part of the file
    EVP_MD_CTX_free(ctx);
    throw InputError::at(path, 0, "", "cannot read the file (a read failed)");
  }
  return hex_digest(ctx);
}

std::string sha256_text(std::string_view text) {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  EVP_DigestUpdate(ctx, text.data(), text.size());
  return hex_digest(ctx);
}

namespace {

using detail::emit_names;
using detail::emit_number;
using detail::emit_numbers;

void emit_digest(YAML::Emitter& e, const FileDigest& f) {
  e << YAML::Key << "file" << YAML::Value << f.path;
  e << YAML::Key << "sha256" << YAML::Value << f.sha256;
  e << YAML::Key << "samples" << YAML::Value << f.samples;
}

void emit_records(YAML::Emitter& e, const std::vector<ValidationRecord>& v) {
  e << YAML::BeginSeq;
  for (const auto& r : v) {
    e << YAML::BeginMap;
    emit_digest(e, r.file);
    e << YAML::Key << "relative_error" << YAML::Value, emit_numbers(e, r.relative_error);
    e << YAML::Key << "relative_error_total" << YAML::Value, emit_number(e, r.relative_error_total);
    e << YAML::Key << "nrmse" << YAML::Value, emit_numbers(e, r.nrmse);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

FileDigest read_digest(detail::YamlMap& m) {
  FileDigest f;
  f.path = m.string("file");
  f.sha256 = m.string("sha256", "");
  f.samples = m.integer("samples", 0);
  return f;
}

std::vector<ValidationRecord> read_records(detail::YamlMap& m, const std::string& key, long n) {
  std::vector<ValidationRecord> v;
  if (!m.has(key)) return (void)m.strings(key, {}), v;
  if (m.node()[key].IsNull() || (m.node()[key].IsSequence() && m.node()[key].size() == 0)) {
    (void)m.raw(key);
    return v;
  }
  for (auto& r : m.maps(key)) {
    ValidationRecord rec;
    rec.file = read_digest(r);
    rec.relative_error = detail::sized(r, "relative_error", n);
    rec.relative_error_total = r.number("relative_error_total");
    rec.nrmse = detail::sized(r, "nrmse", n);
    r.finish();
    v.push_back(rec);
  }
  return v;
}

/// The `base_parameters` section of a spatial arm's model file: the
/// standard names must be the chain's for the extras, every row of P must
/// hold a 1 at its independent parameter and 0 at the others'.
std::shared_ptr<const BaseParameters> read_base(detail::YamlMap& top, const RobotDescription& r,
                                                const RegressorExtras& extras) {
  auto b = top.map("base_parameters");
  auto base = std::make_shared<BaseParameters>();
  base->extras = extras;
  base->standard_names = spatial_parameter_names(r.joints, extras);
  if (b.strings("standard_names") != base->standard_names)
    throw b.error("standard_names", "must be the chain's standard parameters for these extras");
  const auto independent = b.strings("independent");
  base->rank = static_cast<int>(independent.size());
  const auto& sn = base->standard_names;
  for (const auto& name : independent) {
    const auto it = std::find(sn.begin(), sn.end(), name);
    if (it == sn.end()) throw b.error("independent", "unknown standard parameter '" + name + "'");
    base->independent.push_back(static_cast<int>(it - sn.begin()));
  }
  base->definitions = b.strings("definitions");
  if (static_cast<int>(base->definitions.size()) != base->rank)
    throw b.error("definitions", "expected one per independent parameter");
  const auto rows = b.matrix("combination");
  const long p = static_cast<long>(sn.size());
  if (static_cast<int>(rows.size()) != base->rank)
    throw b.error("combination", "expected one row per base parameter");
  base->combination.resize(base->rank, p);
  for (int i = 0; i < base->rank; ++i) {
    const auto& row = rows[static_cast<std::size_t>(i)];
    if (static_cast<long>(row.size()) != p)
      throw b.error("combination", "rows must have " + std::to_string(p) + " entries");
    for (long j = 0; j < p; ++j) base->combination(i, j) = row[static_cast<std::size_t>(j)];
    for (int k = 0; k < base->rank; ++k)
      if (base->combination(i, base->independent[static_cast<std::size_t>(k)]) !=
          (i == k ? 1.0 : 0.0))
        throw b.error("combination", "row " + std::to_string(i + 1) +
                                         " must have 1 at its own independent parameter and 0 at "
                                         "the others'");
    const std::string& own = independent[static_cast<std::size_t>(i)];
    const bool folded = (base->combination.row(i).array() != 0).count() > 1;
    base->names.push_back(folded ? own + "R" : own);
  }
  // P must be the one the robot's own frames give for this independent set:
  // a P edited by hand, or a base section pasted from another robot, would
  // turn θ into other link parameters without a word.
  std::shared_ptr<const BaseParameters> chain;
  try {
    chain = spatial_base_named(*r.spatial, extras, r.coulomb_velocity, base->names);
  } catch (const InputError& why) {
    throw b.error("independent",
                  "is not a base set of the robot's frames (" + std::string(why.what()) + ")");
  }
  const double scale = std::max(1.0, chain->combination.cwiseAbs().maxCoeff());
  for (int i = 0; i < base->rank; ++i)
    for (long j = 0; j < p; ++j)
      if (!(std::abs(base->combination(i, j) - chain->combination(i, j)) <= 1e-6 * scale))
        throw b.error("combination", "row " + std::to_string(i + 1) + " (" +
                                         base->names[static_cast<std::size_t>(i)] + "), entry " +
                                         std::to_string(j + 1) + " (" +
                                         sn[static_cast<std::size_t>(j)] + ") is " +
                                         format_significant(base->combination(i, j), 10) +
                                         ", but the robot's frames give " +
                                         format_significant(chain->combination(i, j), 10) +
                                         ": the base parameters must be those of this robot");
  b.finish();
  return base;
}

}  // namespace

void save_model(const std::string& path, const ModelFile& m,
                const std::vector<std::string>& inputs) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << "hosmo-model/1";
  e << YAML::Key << "robot" << YAML::Value;
  detail::emit_robot(e, m.robot);
  e << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "extras" << YAML::Value, emit_names(e, extras_names(m.extras));
  e << YAML::Key << "names" << YAML::Value, emit_names(e, m.names);
  e << YAML::Key << "values" << YAML::Value, emit_numbers(e, m.values);
  e << YAML::Key << "variances" << YAML::Value, emit_numbers(e, m.covariance.diagonal());
  e << YAML::Key << "std" << YAML::Value, emit_numbers(e, m.covariance.diagonal().cwiseSqrt());
  e << YAML::Key << "covariance" << YAML::Value << YAML::BeginSeq;
  for (long i = 0; i < m.covariance.rows(); ++i) emit_numbers(e, m.covariance.row(i).transpose());
  e << YAML::EndSeq;
  e << YAML::Key << "correlation" << YAML::Value << YAML::BeginSeq;
  {
    const Eigen::VectorXd sd = m.covariance.diagonal().cwiseSqrt().cwiseMax(1e-300);
    const Eigen::MatrixXd corr =
        sd.cwiseInverse().asDiagonal() * m.covariance * sd.cwiseInverse().asDiagonal();
    for (long i = 0; i < corr.rows(); ++i) emit_numbers(e, corr.row(i).transpose());
  }
  e << YAML::EndSeq << YAML::EndMap;
  if (m.base) {
    // β = P π: which standard parameter each base parameter stands for,
    // what is folded into it, and P row by row (docs/formats.md).
    const BaseParameters& b = *m.base;
    e << YAML::Key << "base_parameters" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "standard_names" << YAML::Value, emit_names(e, b.standard_names);
    std::vector<std::string> independent;
    for (int i : b.independent)
      independent.push_back(b.standard_names[static_cast<std::size_t>(i)]);
    e << YAML::Key << "independent" << YAML::Value, emit_names(e, independent);
    e << YAML::Key << "definitions" << YAML::Value << YAML::BeginSeq;
    for (const auto& d : b.definitions) e << d;
    e << YAML::EndSeq;
    e << YAML::Key << "combination" << YAML::Value << YAML::BeginSeq;
    for (long i = 0; i < b.combination.rows(); ++i)
      emit_numbers(e, b.combination.row(i).transpose());
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::Key << "noise" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "variance" << YAML::Value, emit_numbers(e, m.noise_variance);
  e << YAML::Key << "std" << YAML::Value, emit_numbers(e, m.noise_variance.cwiseSqrt());
  e << YAML::EndMap;
  e << YAML::Key << "identification" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "tool_version" << YAML::Value << m.tool_version;
  e << YAML::Key << "method" << YAML::Value << m.method;
  e << YAML::Key << "samples" << YAML::Value << m.samples;
  e << YAML::Key << "condition_number" << YAML::Value, emit_number(e, m.condition_number);
  e << YAML::Key << "rank" << YAML::Value << m.rank;
  e << YAML::Key << "correlation_lag" << YAML::Value << m.correlation_lag;
  e << YAML::Key << "min_inertia_eigenvalue" << YAML::Value,
      emit_number(e, m.min_inertia_eigenvalue);
  e << YAML::Key << "preprocessing" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "cutoff_hz" << YAML::Value, emit_number(e, m.cutoff_hz);
  e << YAML::Key << "filter_order" << YAML::Value << m.filter_order;
  e << YAML::Key << "decimate" << YAML::Value << m.decimate;
  e << YAML::EndMap;
  e << YAML::Key << "inputs" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : m.inputs) {
    e << YAML::BeginMap;
    emit_digest(e, f);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "fit" << YAML::Value, emit_records(e, m.fit);
  e << YAML::Key << "validation" << YAML::Value, emit_records(e, m.validation);
  e << YAML::Key << "warnings" << YAML::Value, emit_names(e, m.warnings);
  if (m.monte_carlo_runs > 0) {
    e << YAML::Key << "monte_carlo" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "runs" << YAML::Value << m.monte_carlo_runs;
    e << YAML::Key << "kind" << YAML::Value << m.monte_carlo_kind;
    e << YAML::Key << "mean" << YAML::Value, emit_numbers(e, m.monte_carlo_mean);
    e << YAML::Key << "variance" << YAML::Value, emit_numbers(e, m.monte_carlo_variance);
    e << YAML::EndMap;
  }
  e << YAML::EndMap << YAML::EndMap;
  std::string text = std::string("# hosmo identified model\n") + e.c_str() + "\n";
  write_file_atomic(path, text, inputs);
}

ModelFile load_model(const std::string& path) {
  detail::YamlMap top = detail::load_yaml_file(path);
  const std::string format = top.string("format");
  if (format != "hosmo-model/1")
    throw top.error("format", "expected 'hosmo-model/1', got '" + format + "'");
  ModelFile m;
  {
    auto r = top.map("robot");
    m.robot = detail::parse_robot(r);
  }
  const long n = m.robot.joints;
  {
    auto p = top.map("parameters");
    m.extras = parse_extras(p.strings("extras", {}), path + ": parameters.extras");
    if (m.robot.is_spatial()) {
      m.base = read_base(top, m.robot, m.extras);
      m.names = m.base->names;
    } else {
      m.names = parameter_names(static_cast<int>(n), m.extras);
    }
    const long np = static_cast<long>(m.names.size());
    if (p.strings("names") != m.names) throw p.error("names", "do not match the joints and extras");
    m.values = detail::sized(p, "values", np);
    const Eigen::VectorXd variances = detail::sized(p, "variances", np);
    for (long i = 0; i < np; ++i)
      if (variances(i) < 0)
        throw p.error("variances", "variance of " + m.names[static_cast<std::size_t>(i)] +
                                       " is negative (" + format_significant(variances(i)) + ")");
    (void)p.numbers("std");
    const auto rows = p.matrix("covariance");
    if (static_cast<long>(rows.size()) != np)
      throw p.error("covariance", "must be " + std::to_string(np) + " × " + std::to_string(np));
    m.covariance.resize(np, np);
    for (long i = 0; i < np; ++i) {
      if (static_cast<long>(rows[static_cast<std::size_t>(i)].size()) != np)
        throw p.error("covariance", "must be " + std::to_string(np) + " × " + std::to_string(np));
      for (long j = 0; j < np; ++j)
        m.covariance(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    }
    (void)p.matrix("correlation");  // derived from the covariance; written for readers
    if ((m.covariance.diagonal().array() < 0).any())
      throw p.error("covariance", "variances must be non-negative");
    const double scale = m.covariance.cwiseAbs().maxCoeff();
    for (long i = 0; i < np; ++i) {
      const double d = m.covariance(i, i);
      if (std::abs(variances(i) - d) > 1e-9 * std::max(std::abs(d), 1e-300) &&
          std::abs(variances(i) - d) > 1e-300)
        throw p.error("variances", "variance of " + m.names[static_cast<std::size_t>(i)] +
                                       " differs from the covariance's diagonal");
      for (long j = 0; j < i; ++j)
        if (std::abs(m.covariance(i, j) - m.covariance(j, i)) > 1e-9 * scale)
          throw p.error("covariance", "is not symmetric (row " + std::to_string(i + 1) +
                                          ", column " + std::to_string(j + 1) + ")");
    }
    if (np > 0 && scale > 0) {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m.covariance);
      const double low = es.eigenvalues().minCoeff();
      if (low < -1e-9 * es.eigenvalues().cwiseAbs().maxCoeff())
        throw p.error("covariance", "is not positive semi-definite (smallest eigenvalue " +
                                        format_significant(low) + ")");
    }
    p.finish();
  }
  {
    auto nz = top.map("noise");
    m.noise_variance = detail::sized(nz, "variance", n);
    (void)nz.numbers("std");
    nz.finish();
  }
  if (top.has("identification")) {
    auto id = top.map("identification");
    m.tool_version = id.string("tool_version", "");
    m.method = id.string("method", "");
    m.samples = id.integer("samples", 0);
    m.condition_number = id.number("condition_number", 0);
    m.rank = id.small_integer("rank", 0);
    m.correlation_lag = id.small_integer("correlation_lag", 0);
    m.min_inertia_eigenvalue = id.number("min_inertia_eigenvalue", 0);
    if (id.has("preprocessing")) {
      auto pp = id.map("preprocessing");
      m.cutoff_hz = pp.number("cutoff_hz", 0);
      m.filter_order = pp.small_integer("filter_order", 0);
      m.decimate = pp.small_integer("decimate", 1);
      pp.finish();
    }
    if (id.has("inputs") && id.node()["inputs"].size() > 0)
      for (auto& f : id.maps("inputs")) {
        m.inputs.push_back(read_digest(f));
        f.finish();
      }
    else
      (void)id.strings("inputs", {});
    m.fit = read_records(id, "fit", n);
    m.validation = read_records(id, "validation", n);
    m.warnings = id.strings("warnings", {});
    if (id.has("monte_carlo")) {
      auto mc = id.map("monte_carlo");
      m.monte_carlo_runs = mc.small_integer("runs");
      m.monte_carlo_kind = mc.string("kind");
      m.monte_carlo_mean = detail::sized(mc, "mean", m.values.size());
      m.monte_carlo_variance = detail::sized(mc, "variance", m.values.size());
      mc.finish();
    }
    id.finish();
  }
  top.finish();
  return m;
}

}  // namespace hosmo
