/// @file
/// The bit-for-bit tests of bundled files (the Panda runs regenerated, the
/// verb digests) hold the last bits of one kind of machine: glibc picks its
/// sin, cos and exp by the CPU (FMA or not), and a build for AVX2 fuses
/// a·b + c and aligns Eigen's vectors otherwise.  `hosmo --version` names
/// these numerics; tests/data/numerics.txt holds those the bundled files
/// were made with.  On other numerics such a test is skipped, saying why.
#pragma once

#include <fstream>
#include <string>

namespace hosmo::test {

/// The first line of tests/data/numerics.txt.
inline std::string bundled_numerics() {
  std::ifstream in(std::string(HOSMO_SOURCE_DIR) + "/tests/data/numerics.txt");
  std::string line;
  std::getline(in, line);
  return line;
}

/// Why a comparison with the bundled bits does not apply to numerics `here`
/// ("" when it does; also when the file is missing, so that the test runs
/// and fails rather than skips).
inline std::string other_numerics(const std::string& here) {
  const std::string bundled = bundled_numerics();
  if (bundled.empty() || here == bundled) return "";
  return "this build's numerics (" + here + ") are not those the bundled files were made with (" +
         bundled +
         ", tests/data/numerics.txt): their last bits differ, so a bit-for-bit "
         "comparison does not apply";
}

}  // namespace hosmo::test
