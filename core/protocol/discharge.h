// The run protocol of docs/model.md, end to end: fill, settle with the orifice closed, open,
// discharge while the probes measure. One function, used by the embedded run, the worker and the
// bench.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/dem/bead_state.h"

#include "core/measure/exit_line_probe.h"
#include "core/measure/flow_rate_probe.h"
#include "core/measure/fluctuations.h"
#include "core/measure/profile_fit.h"
#include "core/protocol/discharge_spec.h"

namespace siloflow::protocol {

enum class Phase { kSettling, kDischarging };
enum class SettleEnd { kEnergyThreshold, kTimeLimit };
enum class DischargeEnd { kMeasured, kEmptied, kClogged, kTimeLimit, kCancelled };

const char* to_string(SettleEnd e);
const char* to_string(DischargeEnd e);

struct Progress {
  Phase phase;
  double phase_time_s;        // time since the phase began (t = 0 at the opening)
  double phase_time_limit_s;  // the phase's time limit, for a progress bar
  std::int64_t beads_above_exit;
  double kinetic_energy_per_bead_erg;
  int blocks_measured;
  int blocks_wanted;
  double current_rate_beads_per_s;  // 0 until the first block
  std::int64_t steps;
};

// The whole state of a run between two chunks of steps (engine, probes, protocol), as bytes that
// run_discharge resumes from: the resumed run continues bitwise the same trajectory and ends with
// the same result as an uninterrupted one.
struct Checkpoint {
  std::string state;
  Phase phase;
  std::int64_t step;
  double sim_time_s;  // since the start of settling
};

// Told what happens as it happens. Called from the thread that runs the discharge.
class DischargeObserver {
 public:
  virtual ~DischargeObserver() = default;
  virtual void on_progress(const Progress&) {}
  virtual void on_block(const measure::FlowRateBlock&) {}
  virtual void on_crossings(const std::vector<dem::ExitCrossing>&) {}
  // The exit-line profiles so far, after each measured block.
  virtual void on_profiles(const measure::ExitProfiles&) {}
  virtual bool cancel_requested() { return false; }
  // Asked between chunks of steps; when it says yes, on_checkpoint gets the run's state.
  virtual bool checkpoint_due() { return false; }
  virtual void on_checkpoint(Checkpoint) {}
};

struct DischargeResult {
  SettleEnd settle_end;
  double settle_time_s;
  double settle_kinetic_energy_per_bead_erg;
  double settle_max_bead_speed_cm_s;  // at the end of settling
  DischargeEnd end;
  double discharge_time_s;    // simulated time from the opening to the end
  double clog_time_s = -1.0;  // time of the last crossing before the clog, when clogged
  measure::FlowRateResult flow;
  // Exit-line measurements over the window of the measured blocks. A fit that cannot be made
  // leaves its optional empty and says why.
  measure::ExitProfiles profiles;
  std::optional<measure::ProfileFit> solid_fraction_fit;  // φ_c, b
  std::optional<measure::ProfileFit> velocity_fit;        // v_c, a
  std::string solid_fraction_fit_error, velocity_fit_error;
  std::optional<measure::Fluctuations> fluctuations;
  std::string fluctuations_error;
  int snapshots_written = 0;
  std::int64_t beads_initial;
  std::int64_t beads_above_exit;  // at the end
  std::int64_t crossings;
  std::int64_t beads_reinjected;
  std::int64_t steps;  // settling and discharge
  double time_step_s;
  double wall_time_s;
  int threads;
};

// Throws std::invalid_argument for an invalid spec and dem::SimulationError if the run fails.
// With `resume_from` (a Checkpoint's state) the run continues from there; a state that cannot be
// read, or that another spec made, throws dem::CheckpointError.
DischargeResult run_discharge(const DischargeSpec& spec, int threads,
                              DischargeObserver* observer = nullptr,
                              std::string_view resume_from = {});

}  // namespace siloflow::protocol
