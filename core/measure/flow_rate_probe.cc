#include "core/measure/flow_rate_probe.h"

#include <stdexcept>
#include <vector>

#include "core/measure/flow_rate_error.h"
#include "core/measure/sample_statistics.h"

namespace siloflow::measure {

FlowRateProbe::FlowRateProbe(FlowRateSettings settings, double bead_mass_g)
    : settings_(settings), bead_mass_g_(bead_mass_g) {
  if (settings.beads_per_block < 1 || settings.skip_blocks < 0 || settings.blocks < 1) {
    throw std::invalid_argument(
        "flow-rate blocks need beads_per_block >= 1, skip_blocks >= 0, "
        "blocks >= 1");
  }
}

std::vector<FlowRateBlock> FlowRateProbe::add(const std::vector<dem::ExitCrossing>& crossings) {
  std::vector<FlowRateBlock> completed;
  const std::size_t per = static_cast<std::size_t>(settings_.beads_per_block);
  for (const auto& c : crossings) {
    times_.push_back(c.time_s);
    if (times_.size() % per != 0) continue;
    const std::size_t block = times_.size() / per - 1;  // over all blocks, transient included
    const double t_end = times_.back();
    const double t_start = block == 0 ? 0.0 : times_[block * per - 1];
    const double rate = static_cast<double>(per) / (t_end - t_start);
    current_rate_ = rate;
    const int measured = static_cast<int>(block) - settings_.skip_blocks;
    if (measured < 0 || measured >= settings_.blocks) continue;
    blocks_.push_back({measured, t_start, t_end, rate});
    completed.push_back(blocks_.back());
  }
  return completed;
}

std::optional<double> FlowRateProbe::last_crossing_time_s() const {
  if (times_.empty()) return std::nullopt;
  return times_.back();
}

bool FlowRateProbe::complete() const {
  return static_cast<int>(blocks_.size()) >= settings_.blocks;
}

void FlowRateProbe::save(dem::StateWriter& out) const {
  out.put_vector(times_);
  out.put<std::uint64_t>(blocks_.size());
  for (const auto& b : blocks_) {  // field by field: a block's padding is not state
    out.put(b.index);
    out.put(b.t_start_s);
    out.put(b.t_end_s);
    out.put(b.rate_beads_per_s);
  }
  out.put(current_rate_.has_value());
  out.put(current_rate_.value_or(0.0));
}

void FlowRateProbe::restore(dem::StateReader& in) {
  times_ = in.get_vector<double>();
  const auto count = in.get<std::uint64_t>();
  if (count > times_.size())
    dem::StateReader::fail("the flow-rate probe has more blocks than beads");
  blocks_.clear();
  for (std::uint64_t k = 0; k < count; ++k) {
    FlowRateBlock b;
    b.index = in.get<int>();
    b.t_start_s = in.get<double>();
    b.t_end_s = in.get<double>();
    b.rate_beads_per_s = in.get<double>();
    blocks_.push_back(b);
  }
  const bool has_rate = in.get<bool>();
  const double rate = in.get<double>();
  current_rate_ = has_rate ? std::optional<double>(rate) : std::nullopt;
}

FlowRateResult FlowRateProbe::result() const {
  FlowRateResult r;
  r.blocks = blocks_;
  r.complete = complete();
  if (blocks_.empty()) return r;
  std::vector<double> rates;
  for (const auto& b : blocks_) rates.push_back(b.rate_beads_per_s);
  const SampleStatistics q = sample_statistics(rates);
  r.mean_beads_per_s = q.mean;
  r.std_beads_per_s = q.std;
  r.sem_beads_per_s = flow_rate_sem(rates);
  r.mass_g_per_s = r.mean_beads_per_s * bead_mass_g_;
  return r;
}

}  // namespace siloflow::measure
