/// @file
/// The output-path policy (see output.hpp).
#include "hosmo/io/output.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <stdexcept>

#include "hosmo/core/error.hpp"

namespace hosmo {

namespace fs = std::filesystem;

// --- temporary files removed on signals --------------------------------------
namespace {

constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
char g_temp_path[kSlots][kPathMax];
volatile std::sig_atomic_t g_temp_state[kSlots];  // 0 free, 1 file, 2 folder
std::atomic<int> g_next_probe{0};

// Recursive removal for the signal handler: open/getdents through opendir is
// not formally async-signal-safe, but the process ends right after it.
void remove_tree_raw(const char* path) {
  if (::unlink(path) == 0) return;
  DIR* d = ::opendir(path);
  if (d) {
    char child[kPathMax];
    while (dirent* e = ::readdir(d)) {
      if (std::strcmp(e->d_name, ".") == 0 || std::strcmp(e->d_name, "..") == 0) continue;
      const std::size_t a = std::strlen(path), b = std::strlen(e->d_name);
      if (a + b + 2 > kPathMax) continue;
      std::memcpy(child, path, a);
      child[a] = '/';
      std::memcpy(child + a + 1, e->d_name, b + 1);
      remove_tree_raw(child);
    }
    ::closedir(d);
  }
  ::rmdir(path);
}

extern "C" void hosmo_cleanup_handler(int sig) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_temp_state[i] == 1) ::unlink(g_temp_path[i]);
    if (g_temp_state[i] == 2) remove_tree_raw(g_temp_path[i]);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

std::string absolute_lexical(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = p;
  return a.lexically_normal().string();
}

std::string canonical_or_lexical(const std::string& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? absolute_lexical(p) : c.lexically_normal().string();
}

bool inside(const std::string& path, const std::string& dir) {
  std::string d = dir;
  if (!d.empty() && d.back() != '/') d += '/';
  return path.size() > d.size() && path.compare(0, d.size(), d) == 0;
}

std::string type_name(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISREG(m)) return "a file";
  return "not a regular file";
}

fs::path parent_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : "."; }

/// Why `dir` cannot hold an output: "does not exist", or what it is instead
/// of a folder ("is a file, not a folder").
std::string missing_folder(const fs::path& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    return "is " + type_name(st.st_mode) + ", not a folder";
  return "does not exist";
}

}  // namespace

int register_temp(const std::string& path, bool is_dir) {
  if (path.size() + 1 > kPathMax) return -1;
  const int start = g_next_probe.fetch_add(1) % kSlots;
  for (int k = 0; k < kSlots; ++k) {
    const int i = (start + k) % kSlots;
    if (g_temp_state[i] != 0) continue;
    std::memcpy(g_temp_path[i], path.c_str(), path.size() + 1);
    g_temp_state[i] = is_dir ? 2 : 1;
    return i;
  }
  return -1;
}

void unregister_temp(int slot) {
  if (slot >= 0 && slot < kSlots) g_temp_state[slot] = 0;
}

void install_cleanup_handlers() {
  struct sigaction sa {};
  sa.sa_handler = hosmo_cleanup_handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  for (int s : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(s, &sa, nullptr);
}

namespace {
// Atomic, not volatile sig_atomic_t: two signals may run the handler on two
// threads at once, and exactly one of them must see that it is the first.
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag is set in a handler");
const char* g_stop_note = nullptr;
std::size_t g_stop_note_size = 0;

extern "C" void hosmo_stop_handler(int sig) {
  if (g_stop.exchange(sig) != 0) {
    hosmo_cleanup_handler(sig);  // the second: as a process without a stop
    return;
  }
  if (g_stop_note) (void)!::write(STDERR_FILENO, g_stop_note, g_stop_note_size);
}

void install_stop_handler(std::initializer_list<int> signals, int flags) {
  struct sigaction sa {};
  sa.sa_handler = hosmo_stop_handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = flags;
  for (int s : signals) ::sigaction(s, &sa, nullptr);
}
}  // namespace

void install_stream_stop_handlers() {
  install_stop_handler({SIGINT, SIGTERM, SIGHUP}, 0);  // no SA_RESTART: a blocked read returns
}

void install_work_stop_handlers(const char* note) {
  g_stop_note = note;
  g_stop_note_size = note ? std::strlen(note) : 0;
  install_stop_handler({SIGINT, SIGTERM, SIGHUP, SIGUSR1}, SA_RESTART);
}

int stop_signal() noexcept { return g_stop.load(); }

void clean_stale_temps(const std::string& target) {
  const fs::path t(target);
  const fs::path dir = parent_of(t);
  std::string prefix(".");  // built by appends: GCC 12 warns falsely on "." + string
  prefix.append(t.filename().string()).append(".tmp.");
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM) continue;  // still running
    std::error_code rm;
    fs::remove_all(it->path(), rm);
    std::fprintf(stderr, "hosmo: warning: removed '%s', left behind by a killed run (pid %ld)\n",
                 it->path().string().c_str(), pid);
  }
}

void check_input_file(const std::string& path, bool allow_stdin) {
  if (path == "-") {
    if (!allow_stdin) throw InputError::at(path, 0, "", "standard input is not allowed here");
    return;
  }
  if (path.empty()) throw InputError("an input path is empty");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError::at(
        path, 0, "",
        errno == ENOENT ? "no such file" : "cannot read: " + std::string(std::strerror(errno)));
  if (!S_ISREG(st.st_mode))
    throw InputError::at(
        path, 0, "",
        "is " + type_name(st.st_mode) + ", not a regular file" +
            (S_ISFIFO(st.st_mode) ? " (for a stream, give '-' and pipe it to standard input)"
                                  : ""));
}

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  check_input_file(path, /*allow_stdin=*/false);
  // O_NONBLOCK: a FIFO put in the file's place since the check does not
  // block the open; fstat then refuses it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw InputError::at(path, 0, "",
                         "cannot open the file for reading: " + std::string(std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError::at(path, 0, "", "not a regular file (it changed while hosmo opened it)");
  }
  auto too_big = [&] {
    ::close(fd);
    return InputError::at(path, 0, "",
                          "larger than " + std::to_string(max_bytes >> 20) +
                              " MiB: not a hosmo text file (a config or a URDF takes kilobytes)");
  };
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) throw too_big();
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buf, sizeof buf);
    if (got > 0) {
      text.append(buf, static_cast<std::size_t>(got));
      if (text.size() > max_bytes) throw too_big();  // it grew while read
    } else if (got == 0) {
      break;
    } else if (errno != EINTR) {
      const int err = errno;
      ::close(fd);
      throw InputError::at(path, 0, "", "cannot read the file: " + std::string(std::strerror(err)));
    }
  }
  ::close(fd);
  return text;
}

// --- the plan ------------------------------------------------------------------
void OutputPlan::input(const std::string& path) {
  if (path.empty() || path == "-") return;
  inputs_.push_back(path);
}

void OutputPlan::output(const std::string& path, const std::string& what) {
  outputs_.push_back({path, what, false});
}

void OutputPlan::output_dir(const std::string& path, const std::string& what) {
  outputs_.push_back({path, what, true});
}

void OutputPlan::check() const {
  std::error_code ec;
  int to_stdout = 0;
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Item& o = outputs_[i];
    if (o.path.empty())
      throw InputError(o.what + (o.dir ? ": the output folder is empty (an unset shell "
                                         "variable?): give a folder name"
                                       : ": the output path is empty (an unset shell variable?): "
                                         "give a file name, or '-'"));
    if (o.path == "-") {
      if (o.dir) throw InputError(o.what + ": '-' is not a folder");
      if (++to_stdout > 1) throw InputError(o.what + ": only one output may be '-'");
      continue;
    }
    const fs::path p(o.path);
    if (p.filename().empty() && !o.dir)
      throw InputError::at(o.path, 0, o.what, "names a folder; give a file name");
    struct stat st {};
    const bool exists = ::stat(o.path.c_str(), &st) == 0;
    if (o.dir) {
      if (exists && !S_ISDIR(st.st_mode))
        throw InputError::at(
            o.path, 0, o.what,
            "exists and is " + type_name(st.st_mode) + "; the output must be a folder");
      const fs::path parent = parent_of(p.filename().empty() ? p.parent_path() : p);
      if (!exists && !fs::is_directory(parent, ec))
        throw InputError::at(
            o.path, 0, o.what,
            "the folder '" + parent.string() + "' it goes in " + missing_folder(parent));
    } else {
      if (exists && S_ISDIR(st.st_mode))
        throw InputError::at(o.path, 0, o.what, "is a folder; give a file name");
      if (exists && (S_ISBLK(st.st_mode) || S_ISSOCK(st.st_mode)))
        throw InputError::at(o.path, 0, o.what,
                             "is " + type_name(st.st_mode) + "; hosmo does not write to it");
      const fs::path dir = parent_of(p);
      if (!fs::is_directory(dir, ec))
        throw InputError::at(o.path, 0, o.what,
                             "output folder '" + dir.string() + "' " + missing_folder(dir));
      if (!exists && ::access(dir.c_str(), W_OK) != 0)
        throw InputError::at(o.path, 0, o.what,
                             "output folder '" + dir.string() + "' is not writable");
    }
    const std::string canon = canonical_or_lexical(o.path);
    for (const auto& in : inputs_) {
      const bool same = exists && fs::exists(in, ec) && fs::equivalent(in, o.path, ec);
      if (same || canonical_or_lexical(in) == canon)
        throw InputError::at(o.path, 0, o.what, "would overwrite the input file '" + in + "'");
      if (o.dir && (inside(canonical_or_lexical(in), canon) ||
                    inside(absolute_lexical(in), absolute_lexical(o.path))))
        throw InputError::at(
            o.path, 0, o.what,
            "the input '" + in + "' lies inside this output folder, which the run writes into");
    }
    for (std::size_t j = 0; j < i; ++j) {
      const Item& e = outputs_[j];
      if (e.path == "-" || e.path.empty()) continue;
      const std::string other = canonical_or_lexical(e.path);
      if (other == canon || (e.dir && inside(canon, other)) || (o.dir && inside(other, canon)))
        throw InputError::at(o.path, 0, o.what, "collides with the output of " + e.what);
    }
  }
}

// --- writing -------------------------------------------------------------------
OutputFile::OutputFile(const std::string& path) : path_(path) {
  if (path.empty()) throw InputError("the output path is empty (give a file name, or '-')");
  if (path == "-") {
    fd_ = STDOUT_FILENO;
    in_place_ = true;
    return;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw InputError::at(path, 0, "", "is a folder; give a file name");
    if (S_ISBLK(st.st_mode) || S_ISSOCK(st.st_mode))
      throw InputError::at(path, 0, "",
                           "is " + type_name(st.st_mode) + "; hosmo does not write to it");
    // A character device or a FIFO: written in place, never replaced.
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0)
      throw InputError::at(path, 0, "",
                           "cannot open for writing: " + std::string(std::strerror(errno)));
    in_place_ = true;
    return;
  }
  const fs::path target(path);
  const fs::path dir = parent_of(target);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError::at(path, 0, "",
                         "output folder '" + dir.string() + "' " + missing_folder(dir));
  clean_stale_temps(path);
  std::string name(".");
  name.append(target.filename().string()).append(".tmp.").append(std::to_string(::getpid()));
  tmp_ = (dir / name).string();
  slot_ = register_temp(tmp_, false);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    unregister_temp(slot_);
    throw InputError::at(
        path, 0, "",
        "cannot create a temporary file in '" + dir.string() + "': " + std::strerror(errno));
  }
}

OutputFile::~OutputFile() {
  if (committed_) return;
  if (!in_place_) {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(tmp_.c_str());
    unregister_temp(slot_);
  } else if (fd_ >= 0 && fd_ != STDOUT_FILENO) {
    ::close(fd_);
  }
}

int write_fully(int fd, const char* p, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) return errno;
    if (w == 0) return EIO;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return 0;
}

void OutputFile::write(std::string_view bytes) {
  if (fd_ == STDOUT_FILENO) std::cout.flush();
  if (const int e = write_fully(fd_, bytes.data(), bytes.size()); e != 0)
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(e));
}

void OutputFile::commit() {
  if (committed_) return;
  if (in_place_) {
    if (fd_ != STDOUT_FILENO) ::close(fd_);
    fd_ = -1;
    committed_ = true;
    return;
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    throw std::runtime_error(path_ + ": write failed (disk full?)");
  }
  fd_ = -1;
  if (::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(
        path_ + ": cannot rename the temporary file into place: " + std::strerror(errno));
  unregister_temp(slot_);
  committed_ = true;
}

void write_output(const std::string& path, std::string_view content) {
  OutputFile f(path);
  f.write(content);
  f.commit();
}

}  // namespace hosmo
