#include "worker/run/discharge.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "worker/dem/simulation.h"

namespace siloflow::run {

const char* to_string(SettleEnd e) {
  return e == SettleEnd::kEnergyThreshold ? "energy_threshold" : "time_limit";
}

const char* to_string(DischargeEnd e) {
  switch (e) {
    case DischargeEnd::kMeasured:
      return "measured";
    case DischargeEnd::kEmptied:
      return "emptied";
    case DischargeEnd::kClogged:
      return "clogged";
    case DischargeEnd::kTimeLimit:
      return "time_limit";
    case DischargeEnd::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

namespace {

// Steps per engine call: short enough for a live display and a prompt cancel, long enough that
// waking the thread team costs nothing.
std::int64_t chunk_steps(double dt) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(0.002 / dt)));
}

bool something_over_orifice(const dem::Simulation& sim) {
  const double r = sim.config().silo.orifice_radius_cm;
  for (const auto& b : sim.beads()) {
    if (std::fabs(b.x) < 0.5 * r && b.z > 0.0) return true;
  }
  return false;
}

}  // namespace

DischargeResult run_discharge(const DischargeSpec& spec, int threads, DischargeObserver* observer) {
  const auto errors = validate(spec);
  if (!errors.empty()) throw std::invalid_argument(errors.front().message());
  const auto started = std::chrono::steady_clock::now();
  DischargeObserver quiet;
  DischargeObserver& obs = observer ? *observer : quiet;

  dem::Simulation sim(spec.simulation, dem::hexagonal_fill(spec.simulation, spec.fill), threads);
  const double dt = sim.time_step_s();
  const std::int64_t chunk = chunk_steps(dt);
  DischargeResult result{};
  result.beads_initial = static_cast<std::int64_t>(sim.bead_count());
  result.threads = threads;
  result.time_step_s = dt;

  // Settle, orifice closed.
  const std::int64_t check_steps =
      std::max<std::int64_t>(1, std::llround(spec.settle.check_interval_s / dt));
  const std::int64_t max_settle_steps = std::llround(spec.settle.max_time_s / dt);
  double ke = sim.kinetic_energy_erg() / static_cast<double>(sim.bead_count());
  result.settle_end = SettleEnd::kTimeLimit;
  while (sim.step_count() < max_settle_steps) {
    if (obs.cancel_requested()) {
      result.end = DischargeEnd::kCancelled;
      result.steps = sim.step_count();
      result.wall_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      return result;
    }
    sim.advance(std::min(check_steps, max_settle_steps - sim.step_count()));
    ke = sim.kinetic_energy_erg() / static_cast<double>(sim.bead_count());
    obs.on_progress({Phase::kSettling, sim.time_s(), spec.settle.max_time_s, result.beads_initial,
                     ke, 0, spec.flow.blocks, 0.0, sim.step_count()});
    if (ke < spec.settle.kinetic_energy_per_bead_erg) {
      result.settle_end = SettleEnd::kEnergyThreshold;
      break;
    }
  }
  result.settle_time_s = sim.time_s();
  result.settle_kinetic_energy_per_bead_erg = ke;
  sim.take_crossings();  // none can happen with the orifice closed; start the count clean

  // Open and discharge; t = 0 at the opening.
  sim.set_orifice_open(true);
  const double t_open = sim.time_s();
  measure::FlowRateProbe probe(spec.flow, sim.constants().mass_g);
  std::vector<dem::ExitCrossing> shifted;
  double last_crossing = 0.0;
  for (;;) {
    sim.advance(chunk);
    const double t = sim.time_s() - t_open;
    shifted = sim.take_crossings();
    for (auto& c : shifted) c.time_s -= t_open;
    if (!shifted.empty()) {
      last_crossing = shifted.back().time_s;
      obs.on_crossings(shifted);
      for (const auto& block : probe.add(shifted)) obs.on_block(block);
    }
    const std::int64_t above = result.beads_initial + sim.beads_reinjected() - probe.crossings();
    obs.on_progress(
        {Phase::kDischarging, t, spec.limits.max_time_s, above,
         sim.kinetic_energy_erg() / static_cast<double>(std::max<std::size_t>(1, sim.bead_count())),
         static_cast<int>(probe.result().blocks.size()), spec.flow.blocks,
         probe.current_rate_beads_per_s().value_or(0.0), sim.step_count()});
    result.beads_above_exit = above;
    if (probe.complete() && spec.limits.stop_when_measured) {
      result.end = DischargeEnd::kMeasured;
      break;
    }
    if (above <= 0) {
      result.end = DischargeEnd::kEmptied;
      break;
    }
    if (t - last_crossing >= spec.limits.clog_time_s) {
      // The flow stopped with beads left. An arch holds beads over the orifice; a flat silo that
      // has run dry keeps only its dead zones, on the floor beside it.
      if (something_over_orifice(sim)) {
        result.end = DischargeEnd::kClogged;
        result.clog_time_s = last_crossing;
      } else {
        result.end = DischargeEnd::kEmptied;
      }
      break;
    }
    if (t >= spec.limits.max_time_s) {
      result.end = probe.complete() ? DischargeEnd::kMeasured : DischargeEnd::kTimeLimit;
      break;
    }
    if (obs.cancel_requested()) {
      result.end = DischargeEnd::kCancelled;
      break;
    }
  }
  result.discharge_time_s = sim.time_s() - t_open;
  result.flow = probe.result();
  result.crossings = probe.crossings();
  result.beads_reinjected = sim.beads_reinjected();
  result.steps = sim.step_count();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace siloflow::run
