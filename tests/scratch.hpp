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

}  // namespace hosmo::test
