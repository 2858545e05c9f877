// The flow rate as the experiments measure it (docs/model.md, "Measurements").
//
// Counting rule: a bead counts once, at the instant its centre first crosses the exit line z = 0
// downward (the engine interpolates the instant within the step). Let t_j be the time of the j-th
// crossing after the orifice opened (t_0 = 0, the opening). Block i spans crossings ΔN·i ..
// ΔN·(i+1) and Q_i = ΔN / (t_{ΔN(i+1)} − t_{ΔN·i}). The first `skip_blocks` blocks are the start-up
// transient; Q is the mean of the next `blocks` blocks, with their sample standard deviation and
// its standard error from batches of blocks (flow_rate_error.h: the blocks are correlated).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/dem/bead_state.h"
#include "core/dem/state_codec.h"

namespace siloflow::measure {

struct FlowRateSettings {
  int beads_per_block = 80;  // ΔN
  int skip_blocks = 5;       // transient: 5 × 80 = 400 beads, as the peers skip
  int blocks = 64;           // blocks averaged into Q
};

struct FlowRateBlock {
  int index;  // 0 = first measured block (after the skipped ones)
  double t_start_s, t_end_s;
  double rate_beads_per_s;  // Q_i
};

struct FlowRateResult {
  std::vector<FlowRateBlock> blocks;  // measured blocks so far (fewer than asked if cut short)
  double mean_beads_per_s = 0.0;      // NaN-free: 0 when no block was measured
  double std_beads_per_s = 0.0;       // sample standard deviation (n − 1); 0 for one block
  double sem_beads_per_s = 0.0;       // the standard error of the mean: flow_rate_sem
  double mass_g_per_s = 0.0;          // mean × bead mass
  bool complete = false;              // all `blocks` measured
};

class FlowRateProbe {
 public:
  FlowRateProbe(FlowRateSettings settings, double bead_mass_g);

  // Crossings in time order. Returns the measured blocks this call completed.
  std::vector<FlowRateBlock> add(const std::vector<dem::ExitCrossing>& crossings);

  std::int64_t crossings() const { return static_cast<std::int64_t>(times_.size()); }
  std::optional<double> last_crossing_time_s() const;
  bool complete() const;
  // The most recent block's rate, transient blocks included (for a live display).
  std::optional<double> current_rate_beads_per_s() const { return current_rate_; }
  FlowRateResult result() const;
  const FlowRateSettings& settings() const { return settings_; }

  // The crossings and blocks so far, for a checkpoint.
  void save(dem::StateWriter& out) const;
  void restore(dem::StateReader& in);

 private:
  FlowRateSettings settings_;
  double bead_mass_g_;
  std::vector<double> times_;
  std::vector<FlowRateBlock> blocks_;
  std::optional<double> current_rate_;
};

}  // namespace siloflow::measure
