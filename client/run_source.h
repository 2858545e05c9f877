// Where the CLI's run queries go: the lab's server when one is configured (unless --local or
// --db says otherwise), else a local store. Both answer with the same messages, and the fits come
// from the same code (wire/cross_run_analysis.h: the server's Fit RPC runs it too), so `runs`,
// `show`, `export`, `fit` and `plot` have one path whatever the source.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/query_commands.h"
#include "client/remote.h"
#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

class RunSource {
 public:
  virtual ~RunSource() = default;
  // Every run the request selects (all pages), in run_id order.
  virtual std::vector<v1::RunSummary> runs(const v1::QueryRunsRequest& request) = 0;
  virtual std::optional<v1::RunResult> run(std::int64_t run_id) = 0;
  virtual v1::FitResponse fit(const v1::QueryRunsRequest& selection) = 0;
  // "run store FILE" or "siloflowd at HOST:PORT", for messages.
  virtual std::string where() const = 0;
};

// Throws UsageError for a store that cannot be opened, or no server or token when one is needed;
// the server's refusals throw CommandError.
std::unique_ptr<RunSource> open_run_source(const QueryOptions& query, const ServerOptions& server);

}  // namespace siloflow::cli
