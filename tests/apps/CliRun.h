// Runs the posh CLI from the source folder, as a user in a checkout would, for the apps tests.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace posh::test {

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

inline std::string readFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `posh ARGUMENTS` in POSH_SOURCE_DIR, its output into `log` (then read back).
inline CliRun runCli(const std::string& arguments, const std::filesystem::path& log) {
  const std::string cmd = std::string("cd ") + POSH_SOURCE_DIR + " && " + POSH_CLI + " " +
                          arguments + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readFile(log)};
}

/// A test with its own scratch folder (named after the test suite and the process), removed
/// afterwards; `cli` runs posh with its output logged there.
class CliFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string suite = ::testing::UnitTest::GetInstance()->current_test_suite()->name();
    dir_ = std::filesystem::temp_directory_path() /
           ("posh_" + suite + "_" + std::to_string(static_cast<long>(getpid())));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  CliRun cli(const std::string& arguments) { return runCli(arguments, dir_ / "log.txt"); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

}  // namespace posh::test
