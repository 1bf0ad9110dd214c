#pragma once
// Test helpers: Eigen comparisons that print both matrices on failure.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace unik::test {

inline ::testing::AssertionResult matricesNear(const Eigen::MatrixXd& actual,
                                               const Eigen::MatrixXd& expected, double tolerance) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure() << "size " << actual.rows() << "x" << actual.cols()
                                         << " != " << expected.rows() << "x" << expected.cols();
  }
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  if (error <= tolerance) return ::testing::AssertionSuccess();
  std::ostringstream out;
  out << "max |difference| " << error << " > " << tolerance << "\nactual:\n"
      << actual << "\nexpected:\n"
      << expected;
  return ::testing::AssertionFailure() << out.str();
}

}  // namespace unik::test
