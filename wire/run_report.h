// The core's result of a run as the API's messages: the run report the worker sends, the server
// stores and every front end reads by field (proto/siloflow/v1/siloflow.proto, RunReport).
#pragma once

#include <vector>

#include "core/measure/fluctuations.h"
#include "core/protocol/discharge.h"
#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::wire {

// Every parameter of the run, defaults resolved and the time step made explicit: what
// identifies the work (the job key hashes it) and what reproduces it (to_discharge_spec).
v1::JobSpec resolved_parameters(const protocol::DischargeSpec& spec);

v1::RunReport to_run_report(const protocol::DischargeSpec& spec,
                            const protocol::DischargeResult& result);

// The exit-line profiles, as a run's report keeps them and as a live snapshot streams them.
v1::ExitProfiles to_exit_profiles(const measure::ExitProfiles& profiles);

v1::FlowRateBlock to_flow_rate_block(const measure::FlowRateBlock& block);

// δv of a stored run's crossings about its fitted v_z profile and its binned v_x, as the run's
// fluctuation statistics define them (measure::velocity_deviations); empty without crossings or a
// v_z fit.
std::vector<measure::VelocityDeviation> velocity_deviations(const v1::RunResult& run);

}  // namespace siloflow::wire
