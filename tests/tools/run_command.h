// Runs a shell command for the tools' end-to-end tests: its exit code and its stdout+stderr.
#ifndef MNDQ_TESTS_TOOLS_RUN_COMMAND_H_
#define MNDQ_TESTS_TOOLS_RUN_COMMAND_H_

#include <sys/wait.h>

#include <cstdio>
#include <string>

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

}  // namespace mndq

#endif  // MNDQ_TESTS_TOOLS_RUN_COMMAND_H_
