// siloflow.v1.JobSpec ⇄ protocol::DischargeSpec. Unset fields of a JobSpec take the engine's defaults;
// a JobSpec made from a DischargeSpec sets every field, so it means the same on any server.
#pragma once

#include "siloflow/v1/siloflow.pb.h"
#include "core/protocol/discharge_spec.h"

namespace siloflow::wire {

protocol::DischargeSpec to_discharge_spec(const v1::JobSpec& spec);
// threads = 0 leaves the choice to the worker.
v1::JobSpec to_job_spec(const protocol::DischargeSpec& spec, int threads);

// The job states' names as the store keeps them (queued, leased, running, succeeded, failed,
// cancelled, clogged), and back; an unknown name is JOB_STATE_UNSPECIFIED, an unknown state "".
const char* job_state_name(v1::JobState state);
v1::JobState job_state_from_name(const std::string& name);

}  // namespace siloflow::wire
