// siloflow.v1.JobSpec ⇄ run::DischargeSpec. Unset fields of a JobSpec take the engine's defaults;
// a JobSpec made from a DischargeSpec sets every field, so it means the same on any server.
#pragma once

#include "siloflow/v1/siloflow.pb.h"
#include "worker/run/discharge_spec.h"

namespace siloflow::api {

run::DischargeSpec to_discharge_spec(const v1::JobSpec& spec);
// threads = 0 leaves the choice to the worker.
v1::JobSpec to_job_spec(const run::DischargeSpec& spec, int threads);

}  // namespace siloflow::api
