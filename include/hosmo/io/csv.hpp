/// @file
/// CSV logs (`hosmo-log/1`): a fast numeric reader and an atomic writer.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hosmo {

/// A numeric table: named columns, stored column by column.
struct CsvTable {
  std::vector<std::string> comments;        ///< '#' lines before the header, without the '#'
  std::vector<std::string> columns;         ///< names of the columns held, in file order
  std::vector<std::string> header;          ///< every name of the file's header row
  std::vector<std::vector<double>> values;  ///< values[c][r]: column c, row r
  std::string source = "<memory>";          ///< file name used in error messages

  [[nodiscard]] std::size_t rows() const { return values.empty() ? 0 : values[0].size(); }
  /// Index of a column by name, or -1.
  [[nodiscard]] int find(std::string_view name) const;
  /// Index of a column by name; InputError naming the file when missing.
  [[nodiscard]] int require(std::string_view name) const;
  /// Appends a column (its size must equal rows() unless the table is empty).
  void add(std::string name, std::vector<double> column);
};

/// Parses CSV text: optional '#' comment lines, one header row, then rows of
/// numbers separated by ','.  Empty lines at the end are ignored.  Errors
/// (ragged rows, text in a number field, an empty file) name `source`, the
/// line and the column.  Non-finite values are accepted here; the log
/// readers reject them where they matter.
/// With `keep`, only the named columns are parsed and kept (the others are
/// skipped unread, which is faster on wide logs); a name not in the header
/// is simply absent from the table.
CsvTable parse_csv(std::string_view text, const std::string& source,
                   const std::vector<std::string>* keep = nullptr);

/// Reads and parses a file ("-" reads standard input).
CsvTable read_csv(const std::string& path, const std::vector<std::string>* keep = nullptr);

/// Formats a table as CSV (shortest round-trip decimal representation, so
/// the output is byte-for-byte reproducible).
std::string format_csv(const CsvTable& table);

/// Writes `content` to `path` atomically: a temporary file in the same folder,
/// flushed, then renamed over `path`.  "-" writes to standard output.  Throws
/// InputError if `path` names one of `inputs` (an input is never overwritten).
void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs = {});

/// Appends the shortest round-trip representation of `v` to `out`.
void append_number(std::string& out, double v);

}  // namespace hosmo
