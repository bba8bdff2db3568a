/// @file
/// CSV reader and writer with std::from_chars / std::to_chars.
#include "hosmo/io/csv.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "hosmo/core/error.hpp"
#include "hosmo/io/output.hpp"

namespace hosmo {

int CsvTable::find(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

void throw_missing_column(const std::string& source, const std::vector<std::string>& header,
                          std::string_view name, std::string_view kind) {
  throw InputError::at(
      source, 0, std::string(name),
      "required column is missing (header has: " +
          [&] {
            std::string s;
            for (const auto& n : header) s += (s.empty() ? "" : ",") + n;
            if (s.size() > 300) {  // cut at a character's start, not inside a UTF-8 one
              std::size_t cut = 300;
              while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
              s = s.substr(0, cut) + "... (" + std::to_string(s.size()) + " bytes)";
            }
            return s;
          }() +
          (kind.empty() ? std::string("; a log of another layout is mapped by the robot "
                                      "file's log_columns)")
                        : "; is it " + std::string(kind) + "?)"));
}

int CsvTable::require(std::string_view name, std::string_view kind) const {
  const int c = find(name);
  // The whole header, not only the columns kept (parse_csv's keep).
  if (c < 0) throw_missing_column(source, header.empty() ? columns : header, name, kind);
  return c;
}

void CsvTable::add(std::string name, std::vector<double> column) {
  columns.push_back(std::move(name));
  values.push_back(std::move(column));
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

/// Drops a leading '+'; false when a '-' follows it ("+-5": one sign at most).
bool drop_plus(std::string_view& s) {
  if (s.empty() || s.front() != '+') return true;
  s.remove_prefix(1);
  return s.empty() || s.front() != '-';
}

}  // namespace

NumberError parse_integer(std::string_view s, long long& v) {
  if (s.empty()) return NumberError::empty;
  if (!drop_plus(s)) return NumberError::not_a_number;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range) return NumberError::out_of_range;
  if (ec != std::errc() || ptr != s.data() + s.size()) return NumberError::not_a_number;
  return NumberError::none;
}

NumberError parse_number(std::string_view s, double& v) {
  s = trim(s);
  if (s.empty()) return NumberError::empty;
  if (!drop_plus(s)) return NumberError::not_a_number;
  const auto* first = s.data();
  const auto* last = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc() && ptr == last)
    return std::isfinite(v) ? NumberError::none : NumberError::not_finite;
  if (ec == std::errc::result_out_of_range && ptr == last) {
    // Underflow (a subnormal or smaller) is read as the nearest double; an
    // overflow is an error, never silently a zero or an infinity.
    char buf[64];
    if (s.size() < sizeof buf) {
      std::memcpy(buf, s.data(), s.size());
      buf[s.size()] = '\0';
      errno = 0;
      const double w = std::strtod(buf, nullptr);
      if (std::isfinite(w) && std::fabs(w) <= 1.0) {
        v = w;
        return NumberError::none;
      }
    }
    return NumberError::out_of_range;
  }
  return NumberError::not_a_number;
}

std::string number_rule(NumberError e, std::string_view field) {
  const std::string f(trim(field));
  switch (e) {
    case NumberError::none:
      return "";
    case NumberError::empty:
      return "empty field, a number is needed";
    case NumberError::not_finite:
      return "'" + f + "' is not a finite number (NaN and infinity are refused)";
    case NumberError::out_of_range:
      return "'" + f + "' is out of range (|x| > 1.8e308)";
    case NumberError::not_a_number:
      break;
  }
  return "'" + f + "' is not a number";
}

namespace {}  // namespace

std::vector<std::string> parse_csv_header(std::string_view line, const std::string& source,
                                          long line_no) {
  std::vector<std::string> names;
  std::size_t p = 0;
  while (true) {
    const std::size_t c = line.find(',', p);
    std::string_view name =
        trim(line.substr(p, c == std::string_view::npos ? std::string_view::npos : c - p));
    // A name in double quotes (CSV quoting, as Python's csv.QUOTE_ALL writes)
    // is the name inside; quotes anywhere else are refused.
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"')
      name = trim(name.substr(1, name.size() - 2));
    if (name.find('"') != std::string_view::npos)
      throw InputError::at(source, line_no, std::string(name),
                           "a column name with a quote or a comma inside is not supported");
    // The first column may be unnamed: pandas' to_csv writes its row index so.
    // Such a column is never read.
    if (name.empty() && !(names.empty() && c != std::string_view::npos))
      throw InputError::at(source, line_no, "",
                           "empty column name in the header row (only the first column may be "
                           "unnamed, as pandas' row index)");
    names.emplace_back(name);
    if (c == std::string_view::npos) break;
    p = c + 1;
  }
  if (names.size() == 1 && names[0].find_first_of(";\t") != std::string::npos)
    throw InputError::at(source, line_no, "",
                         "the header row is one column holding '" +
                             std::string(names[0].find(';') != std::string::npos ? ";" : "\\t") +
                             "': hosmo reads comma-separated logs (write them with ',' between "
                             "fields)");
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (names[i] == names[j])
        throw InputError::at(source, line_no, names[i], "column appears twice in the header");
  return names;
}

long parse_csv_row(std::string_view line, const std::vector<std::string>& names,
                   const std::vector<long>& slot, double* out, const std::string& source,
                   long line_no, bool allow_nonfinite) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const std::size_t ncol = names.size();
  long nonfinite = -1;
  std::size_t p = 0;
  for (std::size_t c = 0; c < ncol; ++c) {
    const bool last = (c + 1 == ncol);
    if (slot[c] >= 0 && p < line.size()) {
      // The common field, a finite number with nothing around it, is
      // parse_number's result without its blank and sign handling; from_chars
      // stops at the field's end, so the comma is not searched for first.
      const char* first = line.data() + p;
      const char* end = line.data() + line.size();
      if (*first != ' ' && *first != '\t' && *first != '+') {
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(first, end, v);
        if (ec == std::errc() && std::isfinite(v) &&
            (last ? ptr == end : ptr != end && *ptr == ',')) {
          out[slot[c]] = v;
          p = static_cast<std::size_t>(ptr - line.data()) + 1;
          continue;
        }
      }
    }
    const std::size_t comma = line.find(',', p);
    if (!last && comma == std::string_view::npos)
      throw InputError::at(
          source, line_no, names[c],
          "row has " + std::to_string(c + 1) + " fields, header has " + std::to_string(ncol));
    if (last && comma != std::string_view::npos)
      throw InputError::at(source, line_no, "",
                           "row has more fields than the header's " + std::to_string(ncol));
    if (slot[c] >= 0) {
      const std::string_view field =
          line.substr(p, comma == std::string_view::npos ? std::string_view::npos : comma - p);
      double v = 0.0;
      const NumberError e = parse_number(field, v);
      if (e == NumberError::not_finite && allow_nonfinite) {
        if (nonfinite < 0) nonfinite = static_cast<long>(c);
      } else if (e != NumberError::none) {
        throw InputError::at(source, line_no, names[c], number_rule(e, field));
      }
      out[slot[c]] = v;
    }
    p = comma + 1;
  }
  return nonfinite;
}

std::string_view strip_bom(std::string_view text) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
    text.remove_prefix(3);
  return text;
}

CsvTable parse_csv(std::string_view text, const std::string& source,
                   const std::vector<std::string>* keep) {
  CsvTable t;
  t.source = source;
  text = strip_bom(text);
  std::size_t pos = 0;
  long line_no = 0;
  bool have_header = false;
  std::vector<long> slot;  // kept column index of each file column, or −1
  std::vector<double> row;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end < text.size() ? end + 1 : text.size();  // the last line may lack its '\n'
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!have_header) {
      if (!line.empty() && line.front() == '#') {
        line.remove_prefix(1);
        t.comments.emplace_back(trim(line));
        continue;
      }
      if (trim(line).empty()) continue;
      t.header = parse_csv_header(line, source, line_no);
      const std::size_t ncol = t.header.size();
      slot.assign(ncol, -1);
      for (std::size_t c = 0; c < ncol; ++c) {
        bool wanted = keep == nullptr && !t.header[c].empty();  // an unnamed index: not read
        if (keep)
          for (const auto& k : *keep) wanted = wanted || k == t.header[c];
        if (wanted) {
          slot[c] = static_cast<long>(t.columns.size());
          t.columns.push_back(t.header[c]);
        }
      }
      t.values.assign(t.columns.size(), {});
      row.assign(t.columns.size(), 0.0);
      {
        std::size_t lines = 1;  // memchr: a byte loop here widens every byte to a 64-bit count
        for (const char* c = text.data() + pos;
             const void* nl =
                 std::memchr(c, '\n', static_cast<std::size_t>(text.data() + text.size() - c));
             ++lines)
          c = static_cast<const char*>(nl) + 1;
        for (auto& col : t.values) col.reserve(lines);
      }
      have_header = true;
      continue;
    }
    if (trim(line).empty()) {
      // Only trailing empty lines are allowed.
      while (pos < text.size()) {
        std::size_t e = text.find('\n', pos);
        if (e == std::string_view::npos) e = text.size();
        if (!trim(text.substr(pos, e - pos)).empty())
          throw InputError::at(source, line_no, "", "empty line inside the data");
        pos = e + 1;
      }
      break;
    }
    (void)parse_csv_row(line, t.header, slot, row.data(), source, line_no);
    for (std::size_t c = 0; c < row.size(); ++c) t.values[c].push_back(row[c]);
  }
  if (!have_header) {
    const std::string what = source == "<stdin>" ? "standard input" : "the file";
    throw InputError::at(source, 0, "",
                         line_no == 0
                             ? "no header row: " + what + " is empty"
                             : "no header row: " + what + " has " + std::to_string(line_no) +
                                   " line(s), all of them comments ('#') or empty");
  }
  return t;
}

std::string read_stdin_text() {
  std::string text(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>{});
  if (text.find('\0') != std::string::npos)
    throw InputError::at("<stdin>", 0, "", "binary data: this is not a CSV text file");
  return text;
}

CsvTable read_csv(const std::string& path, const std::vector<std::string>* keep) {
  if (path == "-") return parse_csv(read_stdin_text(), "<stdin>", keep);
  check_input_file(path);  // before open(): a FIFO with no writer would block
  // Map the file instead of copying it: logs run to tens of megabytes.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK);
  if (fd < 0) throw InputError::at(path, 0, "", "cannot open the file for reading");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError::at(path, 0, "", "not a regular file");
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    return parse_csv(std::string_view(), path, keep);
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) throw InputError::at(path, 0, "", "cannot map the file for reading");
  struct Unmap {
    void* p;
    std::size_t n;
    ~Unmap() { ::munmap(p, n); }
  } guard{map, size};
  const std::string_view text(static_cast<const char*>(map), size);
  if (text.find('\0') != std::string_view::npos)
    throw InputError::at(path, 0, "", "binary data: this is not a CSV text file");
  return parse_csv(text, path, keep);
}

namespace {

/// Throws, before a byte is written, for the first non-finite value in row
/// order (the row and column a reader of the file would meet first).
void check_finite(const CsvTable& table) {
  const std::size_t n = table.rows();
  const bool stamped = !table.columns.empty() && table.columns[0] == "t";
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const double v = table.values[c][r];
      if (!std::isfinite(v))
        throw non_finite_write_error(table.columns[c], r + 1, v,
                                     stamped ? &table.values[0][r] : nullptr);
    }
}

void append_header(std::string& out, const CsvTable& table) {
  for (const auto& c : table.comments) out += "# " + c + "\n";
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (c) out += ',';
    out += table.columns[c];
  }
  out += '\n';
}

/// Rows [r0, r1) of a table that check_finite passed.
void append_rows(std::string& out, const CsvTable& table, std::size_t r0, std::size_t r1) {
  const bool stamped = !table.columns.empty() && table.columns[0] == "t";
  for (std::size_t r = r0; r < r1; ++r) {
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      if (c) out += ',';
      const double v = table.values[c][r];
      if (c == 0 && stamped)
        append_stamp(out, v, table.time_decimals);
      else
        append_number(out, v);
    }
    out += '\n';
  }
}

}  // namespace

std::runtime_error non_finite_write_error(const std::string& column, std::size_t row, double v,
                                          const double* t) {
  std::string at = "column '" + column + "', data row " + std::to_string(row);
  if (t) {
    at += " (t = ";
    append_number(at, *t);
    at += ")";
  }
  return std::runtime_error("refusing to write a non-finite value (" +
                            std::string(std::isnan(v) ? "NaN" : "infinity") + ") in " + at +
                            ": the computation diverged on this input");
}

std::string format_csv(const CsvTable& table) {
  check_finite(table);
  std::string out;
  out.reserve(table.rows() * table.columns.size() * 12 + 256);
  append_header(out, table);
  append_rows(out, table, 0, table.rows());
  return out;
}

void write_csv(const std::string& path, const CsvTable& table) {
  check_finite(table);
  std::string head;
  append_header(head, table);
  write_csv_rows(path, head, table.rows(),
                 [&](std::string& out, std::size_t r) { append_rows(out, table, r, r + 1); });
}

void write_csv_rows(const std::string& path, std::string_view head, std::size_t rows,
                    const std::function<void(std::string&, std::size_t)>& append_row) {
  // A quarter of a megabyte at a time through one buffer: a 300 s log's
  // text is tens of megabytes, which formatted whole would be as many
  // megabytes of fresh memory to fault in, and a copy.
  constexpr std::size_t kFlush = 1 << 18;
  std::string buf;
  buf.reserve(kFlush + (1 << 16));
  buf += head;
  OutputFile f(path);
  for (std::size_t r = 0; r < rows; ++r) {
    append_row(buf, r);
    if (buf.size() >= kFlush) {
      f.write(buf);
      buf.clear();
    }
  }
  f.write(buf);
  f.commit();
}

void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs) {
  OutputPlan plan;
  for (const auto& in : inputs) plan.input(in);
  plan.output(path, "output");
  plan.check();
  write_output(path, content);
}

}  // namespace hosmo
