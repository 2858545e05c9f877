// What `siloflow export` writes and the web view serves for download: the runs' rows, or their
// flow-rate blocks, exit-line profile bins or raw crossings, as one table whose rows are JSON
// objects with the header's keys, written as CSV (a header line of the keys) or a JSON array.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

struct ExportTable {
  std::vector<std::string> header;
  std::vector<nlohmann::ordered_json> rows;
};

// Throws UsageError naming `option` unless `what` is runs, blocks, profiles or crossings.
void check_export_kind(const std::string& what, const char* option);
// `what` of these runs: "runs" reads only their summaries, the others their reports.
ExportTable export_table(const std::string& what, const std::vector<v1::RunResult>& runs);
void write_export(std::ostream& out, const ExportTable& table, bool csv);

}  // namespace siloflow::cli
