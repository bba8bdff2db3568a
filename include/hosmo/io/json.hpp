/// @file
/// A JSON writer for the verbs' --json output (docs/formats.md, "JSON on
/// standard output"), on the one number formatter (hosmo/core/number.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "hosmo/core/number.hpp"

namespace hosmo {

/// A JSON document built in order.  Numbers are shortest round trip; a
/// non-finite number is written as null (JSON has no NaN); strings are
/// escaped.  Keys carry their unit as a suffix (`_s`, `_Nm`) when the value
/// has one (docs/formats.md).
class Json {
 public:
  Json& begin_object(std::string_view key = {}) { return open(key, '{'); }
  Json& end_object() { return close('}'); }
  Json& begin_array(std::string_view key = {}) { return open(key, '['); }
  Json& end_array() { return close(']'); }
  Json& number(std::string_view key, double v);
  Json& integer(std::string_view key, long v);
  Json& boolean(std::string_view key, bool v);
  Json& string(std::string_view key, std::string_view v);
  Json& null(std::string_view key);
  Json& numbers(std::string_view key, const std::vector<double>& v);
  /// Array elements (no key).
  Json& number(double v) { return number({}, v); }
  Json& integer(long v) { return integer({}, v); }
  Json& string(std::string_view v) { return string({}, v); }
  /// A whole JSON value already formatted by another Json (spliced in).
  Json& raw(std::string_view key, std::string_view json);
  [[nodiscard]] const std::string& text() const { return out_; }

 private:
  void key(std::string_view k);
  Json& open(std::string_view k, char bracket);
  Json& close(char bracket);
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
};

/// A JSON string literal (quoted, escaped).
[[nodiscard]] std::string json_quote(std::string_view s);

}  // namespace hosmo
