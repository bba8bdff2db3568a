/// @file
/// CSV logs (`hosmo-log/1`): a fast numeric reader and an atomic writer.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hosmo/core/number.hpp"

namespace hosmo {

/// A numeric table: named columns, stored column by column.
struct CsvTable {
  std::vector<std::string> comments;        ///< '#' lines before the header, without the '#'
  std::vector<std::string> columns;         ///< names of the columns held, in file order
  std::vector<std::string> header;          ///< every name of the file's header row
  std::vector<std::vector<double>> values;  ///< values[c][r]: column c, row r
  std::string source = "<memory>";          ///< file name used in error messages
  /// Decimal places of a first column named "t" when written (append_stamp:
  /// grid_decimals(h) of the sample time; a stamp off that grid keeps every
  /// digit).  -1: shortest round trip.
  int time_decimals = -1;

  [[nodiscard]] std::size_t rows() const { return values.empty() ? 0 : values[0].size(); }
  /// Index of a column by name, or -1.
  [[nodiscard]] int find(std::string_view name) const;
  /// Index of a column by name; InputError naming the file when missing.
  /// The index of column `name`, or an InputError naming the header.  `kind`
  /// names the file the reader expects (say "a tune --history CSV"); empty,
  /// the hint is how a log of another layout is mapped (log_columns).
  [[nodiscard]] int require(std::string_view name, std::string_view kind = {}) const;
  /// Appends a column (its size must equal rows() unless the table is empty).
  void add(std::string name, std::vector<double> column);
};

/// The InputError of a required column missing from `header` (the file
/// `source`'s), with the header in the message: CsvTable::require's, and
/// the log stream's under the file rules.  `kind` as for require.
[[noreturn]] void throw_missing_column(const std::string& source,
                                       const std::vector<std::string>& header,
                                       std::string_view name, std::string_view kind = {});

/// The numeric-field policy of every reader (CSV in file and stream mode,
/// and the YAML loaders): a number is finite and within ±1.8e308; NaN, an
/// infinity, an overflow such as 1e999 and text are errors, never clamped or
/// read as zero.  Underflow (1e-999) reads as the nearest double (0 or a
/// subnormal), as decimal-to-binary conversion does.
enum class NumberError { none, empty, not_a_number, not_finite, out_of_range };

/// Parses one field (surrounding blanks and a leading '+' allowed) by the policy.
NumberError parse_number(std::string_view field, double& v);

/// Parses an integer in decimal digits with one optional sign ("010" is
/// ten; no blanks, no "0x", exponent or "+-"): none, empty, out_of_range
/// (past a long long) or not_a_number.  The YAML loaders' and the command
/// line's integers.
NumberError parse_integer(std::string_view field, long long& v);

/// The rule an error breaks, for a message ("'1e999' is out of range ...").
std::string number_rule(NumberError e, std::string_view field);

/// Parses a header row into its column names: no repeated name, a name in
/// double quotes is the name inside, and only the first column may be
/// unnamed (pandas' row index; its name is "" and it is never read).
std::vector<std::string> parse_csv_header(std::string_view line, const std::string& source,
                                          long line_no);

/// Parses one data row of `names.size()` fields; field c goes to out[slot[c]]
/// when slot[c] >= 0 (skipped otherwise).  A trailing '\r' is ignored.  The
/// one row parser of file and stream mode: errors name `source`, `line_no` and
/// the column.  With `allow_nonfinite`, NaN/inf fields are stored and the
/// index of the first one is returned (-1 when none) instead of an error.
long parse_csv_row(std::string_view line, const std::vector<std::string>& names,
                   const std::vector<long>& slot, double* out, const std::string& source,
                   long line_no, bool allow_nonfinite = false);

/// Parses CSV text: optional '#' comment lines, one header row, then rows of
/// numbers separated by ','.  Empty lines at the end are ignored; a UTF-8
/// byte-order mark at the start is skipped.  Errors (ragged rows, a field
/// that breaks the numeric policy, an empty file) name `source`, the line and
/// the column.
/// With `keep`, only the named columns are parsed and kept (the others are
/// skipped unread, which is faster on wide logs); a name not in the header
/// is simply absent from the table.
CsvTable parse_csv(std::string_view text, const std::string& source,
                   const std::vector<std::string>* keep = nullptr);

/// All of standard input, as text; a NUL byte (binary data) throws
/// InputError naming "<stdin>".
std::string read_stdin_text();

/// Reads and parses a file ("-" reads standard input, named "<stdin>" in
/// messages).
CsvTable read_csv(const std::string& path, const std::vector<std::string>* keep = nullptr);

/// Formats a table as CSV (shortest round-trip decimal representation, so
/// the output is byte-for-byte reproducible).  A non-finite value is never
/// written: it throws std::runtime_error naming the column and the row
/// (the command line exits 1).
std::string format_csv(const CsvTable& table);

/// Writes format_csv(table) to `path` under the output policy
/// (hosmo/io/output.hpp: regular files atomically, devices, FIFOs and "-" in
/// place), formatting a quarter of a megabyte at a time.  A non-finite value
/// throws as format_csv does, before anything is written.
void write_csv(const std::string& path, const CsvTable& table);

/// The error that refuses to write the non-finite value `v` of `column`,
/// data row `row` (from 1), at stamp `*t` when the data has one: the one
/// wording of write_csv and of observe's diagnosis writer.
[[nodiscard]] std::runtime_error non_finite_write_error(const std::string& column, std::size_t row,
                                                        double v, const double* t = nullptr);

/// Writes `head` (comment lines and the header row, each ending in '\n')
/// and then rows 0 .. rows − 1, each appended by `append_row(buffer, r)`, to
/// `path` under the output policy, a quarter of a megabyte at a time, and
/// commits.  write_csv's writer for data that is not a CsvTable (observe's
/// diagnosis, written from its matrices without a copy); the caller checks
/// its values first.
void write_csv_rows(const std::string& path, std::string_view head, std::size_t rows,
                    const std::function<void(std::string&, std::size_t)>& append_row);

/// Writes `content` to `path` under the output policy (hosmo/io/output.hpp):
/// regular files atomically, devices and FIFOs in place, "-" to standard
/// output.  Throws InputError if `path` is one of `inputs` (an input is never
/// overwritten) or cannot be written.
void write_file_atomic(const std::string& path, std::string_view content,
                       const std::vector<std::string>& inputs = {});

}  // namespace hosmo
