/// @file
/// The one output-path policy of hosmo, used by every verb.
///
/// - Every output of a run is declared, with every input, in an OutputPlan,
///   and OutputPlan::check() runs before the first byte is written: a missing
///   folder, an output that is a folder or a block device, two outputs that
///   are one file, an output that is an input (through symlinks, hard links
///   and `..`), or an input inside an output folder is an InputError.
/// - Regular files (and new files) are written atomically: a temporary file
///   `.NAME.tmp.PID` in the same folder, renamed into place.  Temporary files
///   are removed on SIGINT, SIGTERM and SIGHUP; a temporary file that a killed
///   run left behind is removed (and named on stderr) by the next write of
///   the same output.
/// - Other file types (a character device such as /dev/null, a FIFO) and "-"
///   (standard output) are written in place, never replaced.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hosmo {

/// The inputs and outputs of one run, checked together before any write.
class OutputPlan {
 public:
  /// A file the run reads ("-" and empty paths are ignored).
  void input(const std::string& path);
  /// A file the run writes; `what` names it in messages (an option, say "--out").
  void output(const std::string& path, const std::string& what);
  /// A folder the run writes into (it may not exist yet; its parent must).
  void output_dir(const std::string& path, const std::string& what);
  /// Throws InputError for the first rule broken (see the file comment).
  void check() const;

 private:
  struct Item {
    std::string path, what;
    bool dir = false;
  };
  std::vector<std::string> inputs_;
  std::vector<Item> outputs_;
};

/// A file opened for writing under the output policy: write() appends,
/// commit() puts it in place.  Destroyed without commit(), a regular
/// output's temporary file is removed and the target is untouched.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view bytes);
  void commit();
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Written in place ('-', a FIFO, a device): what is written is seen at
  /// once and cannot be taken back.
  [[nodiscard]] bool in_place() const { return in_place_; }

 private:
  std::string path_, tmp_;
  int fd_ = -1;
  int slot_ = -1;
  bool in_place_ = false, committed_ = false;
};

/// Writes all `n` bytes at `p` to `fd`, again after EINTR and after a
/// partial write.  Returns 0, or the errno of the write that failed (EIO
/// for a write that wrote nothing).
[[nodiscard]] int write_fully(int fd, const char* p, std::size_t n) noexcept;

/// Writes `content` to `path` under the output policy (OutputFile + commit).
void write_output(const std::string& path, std::string_view content);

/// Checks a path before it is opened for reading: it exists, it is a regular
/// file (not a folder, a FIFO or a device; "-" is standard input and is
/// allowed when `allow_stdin`).  Throws InputError naming the path.
void check_input_file(const std::string& path, bool allow_stdin = true);

/// read_input_file's default limit: 256 MiB, far above a config or a URDF.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{256} << 20;

/// The whole text of the regular file `path` (check_input_file without
/// standard input, then one open that cannot block on a FIFO swapped in
/// since).  Throws InputError naming the path when it cannot be opened or a
/// read fails, with the system's reason, and when it holds more than
/// `max_bytes` (from its size, before reading it).
std::string read_input_file(const std::string& path, std::size_t max_bytes = kMaxInputFileBytes);

/// Registers a temporary folder to remove (recursively) on SIGINT/SIGTERM/SIGHUP;
/// returns a slot for unregister_temp().  Files go through OutputFile.
int register_temp(const std::string& path, bool is_dir);
void unregister_temp(int slot);

/// Installs the SIGINT, SIGTERM and SIGHUP handlers that remove registered
/// temporary files and folders and then end the process with the signal.
void install_cleanup_handlers();

/// For a stream (observe's '-'): the first SIGINT, SIGTERM or SIGHUP ends
/// the stream instead of the process, so that the rows written so far are
/// kept (every row is whole); a second one removes the temporary files and
/// ends the process, as install_cleanup_handlers().  A blocked read of
/// standard input returns (no SA_RESTART).
void install_stream_stop_handlers();
/// For a long computation that keeps its work (tune): the first SIGINT,
/// SIGTERM, SIGHUP or SIGUSR1 (which mpirun forwards to every rank) is
/// recorded for the computation to stop at its next check, and `note` (a
/// static string; may be null) is written to stderr; a second one removes
/// the temporary files and ends the process.  System calls restart.
void install_work_stop_handlers(const char* note);
/// The signal that asked to stop (either handler), 0 while none has.
[[nodiscard]] int stop_signal() noexcept;

/// Removes stale `.NAME.tmp.PID` files or folders next to `target` whose PID
/// is no longer running, naming each on stderr.
void clean_stale_temps(const std::string& target);

}  // namespace hosmo
