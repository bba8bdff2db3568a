/// @file
/// Scratch paths for tests: one per process, so that tests running side by
/// side (ctest -j runs each test in its own process) never share a file.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace hosmo::test {

/// `<temp>/hosmo_<stem>_<pid><extension>` for `name` = "<stem><extension>".
inline std::filesystem::path scratch_path(const std::string& name) {
  const std::filesystem::path n(name);
  return std::filesystem::temp_directory_path() /
         ("hosmo_" + n.stem().string() + "_" + std::to_string(::getpid()) + n.extension().string());
}

/// scratch_path(name) as a new, empty folder (whatever was there is removed).
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path p = scratch_path(name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace hosmo::test
