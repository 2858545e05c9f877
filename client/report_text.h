// A run's report as a person reads it: what `siloflow run` prints at the end and `siloflow show`
// prints for a stored run, the same text from the same message.
#pragma once

#include <optional>
#include <string>

#include "core/measure/flow_rate_drift.h"
#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

std::string run_report_text(const v1::RunReport& report);

// The drift between the halves of the run's measured blocks (core/measure/flow_rate_drift.h).
std::optional<measure::FlowRateDrift> block_rate_drift(const v1::FlowRate& flow_rate);

}  // namespace siloflow::cli
