// What `siloflow run` prints at the end: one JSON object (--json), or a summary a person reads.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/protocol/discharge.h"

namespace siloflow::wire {

// Every parameter of the run, defaults resolved, units in the key names: what identifies the work.
nlohmann::ordered_json resolved_parameters(const protocol::DischargeSpec& spec);

// Every resolved parameter (units in the key names), how settling and the discharge ended, the
// flow rate with its blocks, and the run's cost.
nlohmann::ordered_json run_report_json(const protocol::DischargeSpec& spec,
                                       const protocol::DischargeResult& result);

std::string run_report_text(const protocol::DischargeSpec& spec, const protocol::DischargeResult& result);

}  // namespace siloflow::wire
