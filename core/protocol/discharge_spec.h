// One discharge run as a user asks for it: the engine's parameters, the fill, the protocol's
// criteria and the probes' settings. The same spec drives the embedded run, the worker and the
// bench.
#pragma once

#include <string>
#include <vector>

#include "core/dem/lattice_fill.h"
#include "core/dem/simulation_config.h"
#include "core/measure/exit_line_probe.h"
#include "core/measure/flow_rate_probe.h"

namespace siloflow::protocol {

// Step 3 of the protocol: settle with the orifice closed until the kinetic energy per bead falls
// below a threshold (and, when a speed is given, the fastest bead is slower than it), or a maximum
// time passes; whichever happened is recorded.
struct SettleCriteria {
  double kinetic_energy_per_bead_erg = 1e-7;
  // 0: not checked. The mean alone lets one rattler in a cage of a large bed stay fast; this
  // bounds every bead, whatever the bed's size (docs/model.md, step 3).
  double max_bead_speed_cm_s = 0.0;
  double max_time_s = 1.0;
  double check_interval_s = 0.005;
};

// Step 5: discharge until the flow rate is measured, the silo empties, it clogs, or time runs out.
struct DischargeLimits {
  double max_time_s = 30.0;  // simulated time after opening
  double clog_time_s = 0.5;  // no crossing for this long while beads remain: clogged
  bool stop_when_measured = true;
};

// Frames for OVITO every `every_s` of discharge (0: none), into `directory`.
struct SnapshotSettings {
  double every_s = 0.0;
  std::string directory;
};

struct DischargeSpec {
  dem::SimulationConfig simulation;
  dem::FillSpec fill;
  SettleCriteria settle;
  DischargeLimits limits;
  measure::FlowRateSettings flow;
  measure::ProfileSettings profiles;
  SnapshotSettings snapshots;
};

// Every rule on the spec (the engine's and the protocol's), each naming its canonical field.
std::vector<dem::ParameterError> validate(const DischargeSpec& spec);

}  // namespace siloflow::protocol
