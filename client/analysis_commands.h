// `siloflow export`, `siloflow fit` and `siloflow plot`: the selected runs, from a local store or
// the lab's server (client/run_source.h), written out, fitted across R, or drawn with gnuplot.
#pragma once

#include <string>
#include <vector>

#include "client/query_commands.h"
#include "client/run_source.h"

namespace siloflow::cli {

// The stored runs of these rows, whole (report included).
std::vector<v1::RunResult> whole_runs_of(RunSource& source,
                                         const std::vector<v1::RunSummary>& rows);

struct ExportOptions {
  std::string what = "runs";   // runs | blocks | profiles | crossings
  std::string format = "csv";  // csv | json
  std::string out;             // file; empty: stdout
};
int export_command(RunSource& source, const QueryOptions& query, const ExportOptions& options);

// The cross-run fits per (β, ε, μ_w, d), as text or as the FitResponse's JSON.
int fit_command(RunSource& source, const QueryOptions& query, bool json);

struct PlotOptions {
  std::string kind;  // flow-rate | profiles | centre | wall-friction | fluctuations
  std::string out;   // FILE.png
};
int plot_command(RunSource& source, const QueryOptions& query, const PlotOptions& options);

}  // namespace siloflow::cli
