/// @file
/// Reader of observe's output (see diagnosis_file.hpp).
#include "hosmo/io/diagnosis_file.hpp"

#include "hosmo/core/error.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/log.hpp"

namespace hosmo {

namespace {
constexpr const char* kDiagnosisKind = "observe's output (hosmo-diagnosis/1)";

Diagnosis diagnosis_from(const CsvTable& dt) {
  const std::string& path = dt.source;
  int n = 0;
  while (dt.find("alarm" + std::to_string(n + 1)) >= 0) ++n;
  if (n < 1) throw InputError::at(path, 0, "alarm1", "not a diagnosis file (no alarm columns)");
  if (dt.rows() < 1) throw InputError::at(path, 0, "", "the diagnosis has no rows");
  Diagnosis d;
  for (const auto& c : dt.comments)  // "# log: PATH", as observe writes it
    if (c.rfind("log: ", 0) == 0) d.log = c.substr(5);
  const long m = static_cast<long>(dt.rows());
  d.t = Eigen::Map<const Eigen::VectorXd>(
      dt.values[static_cast<std::size_t>(dt.require("t", kDiagnosisKind))].data(), m);
  for (long k = 1; k < m; ++k)
    if (!(d.t(k) > d.t(k - 1)))
      throw InputError::at(path, first_data_line(dt) + k, "t", "time is not strictly increasing");
  d.alarm.resize(n, m);
  d.fault_estimate.resize(n, m);
  for (int i = 0; i < n; ++i) {
    const auto& a = dt.values[static_cast<std::size_t>(
        dt.require("alarm" + std::to_string(i + 1), kDiagnosisKind))];
    const auto& f = dt.values[static_cast<std::size_t>(
        dt.require("fault_est" + std::to_string(i + 1), kDiagnosisKind))];
    for (long k = 0; k < m; ++k) {
      const double alarm = a[static_cast<std::size_t>(k)];
      if (alarm != 0.0 && alarm != 1.0)
        throw InputError::at(path, first_data_line(dt) + k, "alarm" + std::to_string(i + 1),
                             "an alarm is 0 or 1");
      d.alarm(i, k) = alarm != 0.0;
      d.fault_estimate(i, k) = f[static_cast<std::size_t>(k)];
    }
  }
  return d;
}
}  // namespace

Diagnosis read_diagnosis(const std::string& path) { return diagnosis_from(read_csv(path)); }

Diagnosis parse_diagnosis(std::string_view text, const std::string& source) {
  return diagnosis_from(parse_csv(text, source));
}

}  // namespace hosmo
