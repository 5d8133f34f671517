// Runs a shell command for the tools' end-to-end tests: its exit code and its stdout+stderr.
#ifndef MNDQ_TESTS_TOOLS_RUN_COMMAND_H_
#define MNDQ_TESTS_TOOLS_RUN_COMMAND_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gtest/gtest.h"

namespace mndq {

struct CommandResult {
  int exit_code;
  std::string output;  // stdout and stderr
};

inline CommandResult RunCommand(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// A file's whole text ("" when it cannot be read).
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// An empty folder path for one test's files: `test`_`name`_<pid> under gtest's temporary
// folder (ctest runs tests in parallel, each in its own process).
inline std::string FreshTestDir(const std::string& test, const std::string& name) {
  const std::string dir = testing::TempDir() + test + "_" + name + "_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace mndq

#endif  // MNDQ_TESTS_TOOLS_RUN_COMMAND_H_
