// Runs the posh CLI from the source folder, as a user in a checkout would, for the apps tests.
#pragma once

#include <sys/wait.h>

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

}  // namespace posh::test
