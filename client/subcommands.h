// The subcommands of `siloflow`, one registration each: its options on the parser, and what it
// does once parsed.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace siloflow::cli {

struct Subcommand {
  CLI::App* app;
  std::function<int()> run;  // throws UsageError, CommandError or StoreError
};

std::vector<Subcommand> register_subcommands(CLI::App& parser);

}  // namespace siloflow::cli
