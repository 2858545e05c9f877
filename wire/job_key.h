// The job key: identical work (the same resolved parameters, seed included, and the same engine
// version) has one key, so the server runs it once and answers twins from the store.
#pragma once

#include <string>

#include "core/protocol/discharge_spec.h"
#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::wire {

// 64-bit FNV-1a of a text, as 16 hex digits.
std::string fingerprint(const std::string& text);

// The parameters as sorted JSON with every number to 12 significant digits, so that 1 and 1.0,
// or 0.1 + 0.2 and 0.3, are the same parameters. `threads` is left out: it changes no result.
std::string canonical_parameters(const v1::JobSpec& resolved);

// fingerprint(engine version | canonical parameters).
std::string job_key(const std::string& engine_version, const v1::JobSpec& resolved);
// This engine's key for a spec.
std::string job_key(const protocol::DischargeSpec& spec);

}  // namespace siloflow::wire
