// Runs a shell command line and collects what it prints: the CLI tests' way of calling the siloflow
// binary the build made.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace siloflow::testing {

struct CliOutcome {
  int status;       // exit status, −1 if it did not exit
  std::string out;  // stdout and stderr together
};

inline CliOutcome run_shell_command(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer{};
  while (pipe && fgets(buffer.data(), buffer.size(), pipe)) out += buffer.data();
  const int raw = pipe ? pclose(pipe) : -1;
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out};
}

}  // namespace siloflow::testing
