// What the end-to-end tests of the report commands (kfold_run_test, reproduce_test) share:
// running bin/camrl through a shell, reading a file whole, and a fixture with a scratch
// directory of the test's own and the source tree's path.
#ifndef CAMRL_TOOLS_REPORT_COMMAND_TEST_FIXTURE_H_
#define CAMRL_TOOLS_REPORT_COMMAND_TEST_FIXTURE_H_

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace camrl::report_test {

namespace fs = std::filesystem;

// Runs a shell command, returns its exit status and (stdout + stderr).
inline int Shell(const std::string& cmd, std::string* out) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  std::size_t n;
  out->clear();
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CommandTest : public ::testing::Test {
 protected:
  // The scratch directory is <temp>/<scratch_prefix><pid>, so parallel runs stay apart.
  explicit CommandTest(std::string scratch_prefix) : scratch_prefix_(std::move(scratch_prefix)) {}
  void SetUp() override {
    dir_ = fs::temp_directory_path() / (scratch_prefix_ + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const char* src = std::getenv("CAMRL_SOURCE_DIR");
    src_ = src != nullptr ? src : CAMRL_TEST_SOURCE_DIR;
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  std::string src_;

 private:
  std::string scratch_prefix_;
};

}  // namespace camrl::report_test

#endif  // CAMRL_TOOLS_REPORT_COMMAND_TEST_FIXTURE_H_
