/// @file
/// Tolerance-aware Eigen comparison for GoogleTest that prints both sides and
/// their difference.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace hosmo::test {

template <typename A, typename B>
::testing::AssertionResult MatNear(const char* ea, const char* eb, const char*, const A& a,
                                   const B& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << ea << " and " << eb << " differ in size";
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << ea << " vs " << eb << ": max |diff| = " << err << " > " << tol << "\n"
     << ea << " =\n"
     << a << "\n"
     << eb << " =\n"
     << b << "\ndiff =\n"
     << (a - b);
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace hosmo::test

#define EXPECT_MAT_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::hosmo::test::MatNear, a, b, tol)
#define ASSERT_MAT_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::hosmo::test::MatNear, a, b, tol)
