// A run's row in the store, derived from its report alone: every RunSummary field but run_id,
// job_key, owner and created_at, which the store and the caller give.
#pragma once

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::storage {

v1::RunSummary summary_of(const v1::RunReport& report);

// The report's flow-rate standard error taken from its blocks by this build's rule
// (measure::flow_rate_sem), whoever measured it: a worker of an older build, or a store written
// before schema 8, may carry std/√n. A report with fewer than two blocks keeps its own.
void take_flow_rate_error(v1::RunReport& report);

// A report stored before schema 4 (a JSON object read back by string keys) as the message it
// would be today. Throws StoreError when the text is not such a report.
v1::RunReport report_from_legacy_json(const std::string& json);

}  // namespace siloflow::storage
