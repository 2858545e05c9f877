// Runs the siloflow binary the build made, with a shell command line, and collects its output.
#pragma once

#include <string>

#include "tests/shell_command.h"

namespace siloflow::testing {

// `prefix` goes before the binary (environment settings), `args` after it.
inline CliOutcome run_siloflow(const std::string& args, const std::string& prefix = "") {
  return run_shell_command(prefix + " " + SILOFLOW_CLI_PATH + " " + args);
}

}  // namespace siloflow::testing
