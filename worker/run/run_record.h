// A finished embedded run as the store keeps it: the report's parameters in canonical form (the
// job key hashes them with the engine version and the seed), the whole report as the result.
#pragma once

#include <nlohmann/json.hpp>

#include "storage/run_store.h"
#include "worker/run/discharge.h"

namespace siloflow::report {

// Numbers rounded to 12 significant digits and keys sorted, so that 1 and 1.0, or 0.1 + 0.2 and
// 0.3, are the same parameters.
std::string canonical_parameters(const nlohmann::ordered_json& parameters);

storage::RunRecord make_run_record(const run::DischargeSpec& spec, const run::DischargeResult& r,
                                   const nlohmann::ordered_json& report, const std::string& owner);

// The current user's name, for the owner column.
std::string current_user();

}  // namespace siloflow::report
