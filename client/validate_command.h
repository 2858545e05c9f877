// `siloflow validate`: the studies behind the paper's figures (client/validate_plan.h) run on the
// lab's server when one is configured (each point a job: identical work is the server's to share),
// else here into a local store; either way a run of the same work already done is reused, so an
// interrupted validation resumes where it stopped and a second one only writes the report. Then
// every claim of client/validate_claims.h is checked and DIR/REPORT.md written with the CLI's
// figures.
#pragma once

#include <string>

#include "client/remote.h"

namespace siloflow::cli {

struct ValidateOptions {
  std::string scale = "tiny";
  std::string out = "siloflow-validation";  // the report's folder
  std::string db;                           // empty: DIR/runs.sqlite
  ServerOptions server;  // when one is configured (and neither --local nor --db): run there
  bool local = false;
  int threads = 1;  // of the engine, when run here
  bool quiet = false;
  // Write the report from the runs the local store holds, simulating nothing: an interim report
  // of a validation that is still running, or was stopped. The points without a run are listed
  // as not run yet.
  bool report_only = false;
  // Seeds in all for the points of a claim not resolved (docs/validation.md, "Seeds"); 0: the
  // scale's own (ValidationPlan::max_seeds).
  int max_seeds = 0;
};

// 0 when the report is written and no claim failed (at tiny, whatever the verdicts); 1 when a
// claim failed (0 for an interim report); throws UsageError for a bad scale, a folder or store
// that cannot be written, or --report-only with a server to run on or without a store.
int validate_command(const ValidateOptions& options);

}  // namespace siloflow::cli
