/// @file
/// CSV reader and writer with std::from_chars / std::to_chars.
#include "hosmo/io/csv.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "hosmo/io/error.hpp"

namespace hosmo {

int CsvTable::find(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

int CsvTable::require(std::string_view name) const {
  const int c = find(name);
  if (c < 0)
    throw InputError::at(
        source, 0, std::string(name), "required column is missing (header has: " + [&] {
          std::string s;
          for (const auto& n : columns) s += (s.empty() ? "" : ",") + n;
          return s;
        }() + ")");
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

bool parse_double(std::string_view s, double& v) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto* first = s.data();
  const auto* last = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc::result_out_of_range) {
    // Subnormal underflow is fine; overflow becomes ±inf and is rejected later.
    return ptr == last;
  }
  return ec == std::errc() && ptr == last;
}

}  // namespace

CsvTable parse_csv(std::string_view text, const std::string& source,
                   const std::vector<std::string>* keep) {
  CsvTable t;
  t.source = source;
  std::size_t pos = 0;
  long line_no = 0;
  bool have_header = false;
  std::size_t ncol = 0;
  std::vector<long> slot;              // kept column index of each file column, or −1
  std::vector<std::string> all_names;  // every header name, for messages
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
      std::size_t p = 0;
      while (true) {
        const std::size_t c = line.find(',', p);
        const std::string_view name =
            trim(line.substr(p, c == std::string_view::npos ? std::string_view::npos : c - p));
        if (name.empty())
          throw InputError::at(source, line_no, "", "empty column name in the header row");
        t.columns.emplace_back(name);
        if (c == std::string_view::npos) break;
        p = c + 1;
      }
      for (std::size_t i = 0; i < t.columns.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if (t.columns[i] == t.columns[j])
            throw InputError::at(source, line_no, t.columns[i],
                                 "column appears twice in the header");
      ncol = t.columns.size();
      slot.assign(ncol, -1);
      {
        std::vector<std::string> kept;
        for (std::size_t c = 0; c < ncol; ++c) {
          bool wanted = keep == nullptr;
          if (keep)
            for (const auto& k : *keep) wanted = wanted || k == t.columns[c];
          if (wanted) {
            slot[c] = static_cast<long>(kept.size());
            kept.push_back(t.columns[c]);
          }
        }
        all_names = t.columns;
        t.header = t.columns;
        t.columns = kept;
      }
      t.values.assign(t.columns.size(), {});
      {
        const auto lines = static_cast<std::size_t>(std::count(
                               text.begin() + static_cast<long>(pos), text.end(), '\n')) +
                           1;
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
    std::size_t p = 0;
    for (std::size_t c = 0; c < ncol; ++c) {
      const std::size_t comma = line.find(',', p);
      const bool last = (c + 1 == ncol);
      if (!last && comma == std::string_view::npos)
        throw InputError::at(
            source, line_no, t.columns[c],
            "row has " + std::to_string(c + 1) + " fields, header has " + std::to_string(ncol));
      if (last && comma != std::string_view::npos)
        throw InputError::at(source, line_no, "",
                             "row has more fields than the header's " + std::to_string(ncol));
      if (slot[c] >= 0) {
        const std::string_view field =
            line.substr(p, comma == std::string_view::npos ? std::string_view::npos : comma - p);
        double v = 0.0;
        if (!parse_double(field, v))
          throw InputError::at(source, line_no, all_names[c],
                               "'" + std::string(trim(field)) + "' is not a number");
        t.values[static_cast<std::size_t>(slot[c])].push_back(v);
      }
      p = comma + 1;
    }
  }
  if (!have_header) throw InputError::at(source, 0, "", "no header row: the file is empty");
  return t;
}

CsvTable read_csv(const std::string& path, const std::vector<std::string>* keep) {
  if (path == "-") {
    std::string text(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>{});
    if (text.find('\0') != std::string::npos)
      throw InputError::at(path, 0, "", "binary data: this is not a CSV text file");
    return parse_csv(text, path, keep);
  }
  // Map the file instead of copying it: logs run to tens of megabytes.
  const int fd = ::open(path.c_str(), O_RDONLY);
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

void append_number(std::string& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  out.append(buf, ptr);
}

std::string format_csv(const CsvTable& table) {
  std::string out;
  out.reserve(table.rows() * table.columns.size() * 12 + 256);
  for (const auto& c : table.comments) out += "# " + c + "\n";
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    if (c) out += ',';
    out += table.columns[c];
  }
  out += '\n';
  const std::size_t n = table.rows();
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      if (c) out += ',';
      append_number(out, table.values[c][r]);
    }
    out += '\n';
  }
  return out;
}

void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (path == "-") {
    std::cout.write(content.data(), static_cast<std::streamsize>(content.size()));
    std::cout.flush();
    return;
  }
  std::error_code ec;
  for (const auto& in : inputs) {
    if (in == "-") continue;
    if (fs::exists(in, ec) && fs::exists(path, ec) && fs::equivalent(in, path, ec))
      throw InputError::at(path, 0, "", "output would overwrite the input file '" + in + "'");
  }
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw InputError::at(path, 0, "", "output folder '" + dir.string() + "' does not exist");
  std::string tmp_name(".");
  tmp_name.append(target.filename().string()).append(".tmp.").append(std::to_string(::getpid()));
  const fs::path tmp = dir / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError::at(path, 0, "", "cannot create a temporary file in '" + dir.string() + "'");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw std::runtime_error(path + ": write failed (disk full?)");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot rename the temporary file into place");
  }
}

}  // namespace hosmo
