// `siloflow runs` and `siloflow show`: the selected runs as a table, CSV or JSON, and one run
// whole, from a local store or the lab's server alike (client/run_source.h).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

class RunSource;

struct QueryOptions {
  std::string beta, radius, gap, wall_friction, state, owner;
  std::string diameter = "0.1cm";  // the bead a length in d means in the filters
  std::string db;                  // empty: the per-user default store
  bool local = false;              // this machine's store, even when a server is configured
  bool json = false, csv = false;
  std::string sort = "id";  // id, beta, R, gap, mu_w, Q

  void add_filters(CLI::App& command);
  void add_store(CLI::App& command);
  // Throws UsageError for a malformed, empty or inverted range.
  v1::QueryRunsRequest resolve() const;
  std::string store_path() const;
};

// The table, CSV or JSON array of `siloflow runs`.
void print_runs(const std::vector<v1::RunSummary>& runs, const QueryOptions& options);
int runs_command(RunSource& source, const QueryOptions& options);
int show_command(RunSource& source, std::int64_t run_id, bool json);

}  // namespace siloflow::cli
