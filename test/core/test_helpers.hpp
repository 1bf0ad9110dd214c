#pragma once
// Test helpers: Eigen comparisons that print both matrices on failure.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "unik_search/core/measurement.hpp"
#include "test_measurements.hpp"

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

// rowsMeasurement: test_measurements.hpp (one copy).

// Runs a command line tool with stdout and stderr captured in output_; a fresh
// scratch directory dir_ per test.
class ToolTest : public ::testing::Test {
 protected:
  explicit ToolTest(const std::string& name)
      : dir_(std::filesystem::temp_directory_path() / name),
        log_((std::filesystem::temp_directory_path() / (name + ".log")).string()) {}
  // Exit status of `executable args`, -1 when it did not exit normally.
  int runTool(const std::string& executable, const std::string& args) {
    const std::string command = executable + " " + args + " >" + log_ + " 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream in(log_);
    output_.assign(std::istreambuf_iterator<char>(in), {});
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  void SetUp() override {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  std::filesystem::path dir_;
  std::string log_;
  std::string output_;
};

}  // namespace unik::test
