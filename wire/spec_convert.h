// siloflow.v1.JobSpec ⇄ protocol::DischargeSpec. Unset fields of a JobSpec take the engine's
// defaults; a JobSpec made from a DischargeSpec sets every field, so it means the same on any
// server.
#pragma once

#include "core/protocol/discharge_spec.h"
#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::wire {

protocol::DischargeSpec to_discharge_spec(const v1::JobSpec& spec);
// threads = 0 leaves the choice to the worker.
v1::JobSpec to_job_spec(const protocol::DischargeSpec& spec, int threads);

}  // namespace siloflow::wire
