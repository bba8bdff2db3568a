/// @file
/// The JSON writer (see json.hpp).
#include "hosmo/io/json.hpp"

#include <cmath>
#include <cstdio>

namespace hosmo {

std::string json_quote(std::string_view s) {
  std::string o = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o + "\"";
}

void Json::key(std::string_view k) {
  if (!first_.empty()) {
    if (!first_.back()) out_ += ", ";
    first_.back() = false;
  }
  if (!k.empty()) out_ += json_quote(k) + ": ";
}

Json& Json::open(std::string_view k, char bracket) {
  key(k);
  out_ += bracket;
  first_.push_back(true);
  return *this;
}
Json& Json::close(char bracket) {
  out_ += bracket;
  first_.pop_back();
  return *this;
}
Json& Json::number(std::string_view k, double v) {
  key(k);
  if (std::isfinite(v))
    append_number(out_, v);
  else
    out_ += "null";
  return *this;
}
Json& Json::integer(std::string_view k, long v) {
  key(k);
  out_ += std::to_string(v);
  return *this;
}
Json& Json::boolean(std::string_view k, bool v) {
  key(k);
  out_ += v ? "true" : "false";
  return *this;
}
Json& Json::string(std::string_view k, std::string_view v) {
  key(k);
  out_ += json_quote(v);
  return *this;
}
Json& Json::null(std::string_view k) {
  key(k);
  out_ += "null";
  return *this;
}
Json& Json::numbers(std::string_view k, const std::vector<double>& v) {
  begin_array(k);
  for (const double x : v) number(x);
  return end_array();
}
Json& Json::raw(std::string_view k, std::string_view json) {
  key(k);
  out_ += json;
  return *this;
}

}  // namespace hosmo
