// `siloflow runs` and `siloflow show`: the store's runs as a table, CSV or JSON, and one run whole.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "storage/run_store.h"

namespace siloflow::cli {

struct QueryOptions {
  std::string beta, radius, gap, wall_friction, state, owner;
  std::string db;      // empty: the per-user default store
  bool local = false;  // this machine's store, even when a server is configured
  bool json = false, csv = false;
  std::string sort = "id";  // id, beta, R, gap, mu_w, Q

  void add_filters(CLI::App& command);
  void add_store(CLI::App& command);
  // Throws UsageError for a malformed, empty or inverted range.
  storage::RunQuery resolve() const;
  std::string store_path() const;
};

int runs_command(const QueryOptions& options);
// The table, CSV or JSON array of `siloflow runs`, the same for a local store and a server.
void print_runs(const std::vector<storage::RunRecord>& runs, const QueryOptions& options);
int show_command(std::int64_t run_id, const QueryOptions& options);

}  // namespace siloflow::cli
