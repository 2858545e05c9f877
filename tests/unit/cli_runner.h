// Runs the siloflow binary the build made, with a shell command line, and collects its output.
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

// `prefix` goes before the binary (environment settings), `args` after it.
inline CliOutcome run_siloflow(const std::string& args, const std::string& prefix = "") {
  const std::string command = prefix + " " + SILOFLOW_CLI_PATH + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer{};
  while (pipe && fgets(buffer.data(), buffer.size(), pipe)) out += buffer.data();
  const int raw = pipe ? pclose(pipe) : -1;
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out};
}

}  // namespace siloflow::testing
