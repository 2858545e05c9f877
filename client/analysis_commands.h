// `siloflow export`, `siloflow fit` and `siloflow plot`: the selected runs, whole, from the local
// store or the server, written out, fitted across R, or drawn with gnuplot.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "client/query_commands.h"
#include "client/remote.h"
#include "storage/run_store.h"

namespace siloflow::cli {

// The runs the filters select, with blocks, profile and report.
std::vector<storage::RunRecord> fetch_whole_runs(const QueryOptions& query,
                                                 const ServerOptions& server);

struct ExportOptions {
  std::string what = "runs";   // runs | blocks | profiles | crossings
  std::string format = "csv";  // csv | json
  std::string out;             // file; empty: stdout
};
int export_command(const std::vector<storage::RunRecord>& runs, const ExportOptions& options);

int fit_command(const std::vector<storage::RunRecord>& runs, bool json);

struct PlotOptions {
  std::string kind;  // flow-rate | profiles | centre | wall-friction | fluctuations
  std::string out;   // FILE.png
};
int plot_command(const std::vector<storage::RunRecord>& runs, const PlotOptions& options);

}  // namespace siloflow::cli
