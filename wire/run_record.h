// A finished embedded run as the store keeps it: the report's parameters in canonical form (the
// job key hashes them with the engine version and the seed), the whole report as the result.
#pragma once

#include <nlohmann/json.hpp>

#include "storage/run_store.h"
#include "core/protocol/discharge.h"

namespace siloflow::wire {

// Numbers rounded to 12 significant digits and keys sorted, so that 1 and 1.0, or 0.1 + 0.2 and
// 0.3, are the same parameters.
std::string canonical_parameters(const nlohmann::ordered_json& parameters);

// fingerprint(engine version | seed | canonical parameters): identical work has one key.
std::string job_key(const std::string& engine_version, std::uint64_t seed,
                    const nlohmann::ordered_json& parameters);
std::string job_key(const protocol::DischargeSpec& spec);  // this engine's

// The record of a finished run, from its report alone (the worker sends the report, the server
// stores it; the embedded run does the same in-process).
storage::RunRecord run_record_from_report(const nlohmann::ordered_json& report,
                                          const std::string& owner);

// The current user's name, for the owner column.
std::string current_user();

}  // namespace siloflow::wire
