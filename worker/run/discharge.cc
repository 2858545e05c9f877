#include "worker/run/discharge.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <cstdio>
#include <filesystem>

#include "worker/dem/simulation.h"
#include "worker/measure/snapshot_writer.h"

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

// Frames for OVITO at t = 0, every_s, 2·every_s, ... after the opening, and the walls once.
class Snapshots {
 public:
  Snapshots(const DischargeSpec& spec, dem::Simulation& sim)
      : spec_(spec), sim_(sim), open_step_(sim.step_count()) {
    if (spec.snapshots.every_s <= 0.0) return;
    every_steps_ =
        std::max<std::int64_t>(1, std::llround(spec.snapshots.every_s / sim.time_step_s()));
    std::filesystem::create_directories(spec.snapshots.directory);
    measure::write_walls(spec.snapshots.directory, sim.walls(),
                         spec.simulation.silo.gap_over_d * spec.simulation.material.diameter_cm);
    write();
  }
  std::int64_t steps_to_next() const {
    if (every_steps_ == 0) return INT64_MAX;
    const std::int64_t since = sim_.step_count() - open_step_;
    return every_steps_ - since % every_steps_;
  }
  void maybe_write() {
    if (every_steps_ > 0 && (sim_.step_count() - open_step_) % every_steps_ == 0) write();
  }
  int written() const { return written_; }

 private:
  void write() {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%06d.dump", written_);
    const auto beads = sim_.beads();
    measure::write_lammps_dump(
        spec_.snapshots.directory + name,
        {sim_.step_count() - open_step_, sim_.time_s() - sim_.time_step_s() * double(open_step_),
         0.5 * spec_.simulation.material.diameter_cm,
         spec_.simulation.silo.gap_over_d * spec_.simulation.material.diameter_cm,
         spec_.simulation.silo.width_cm, &beads});
    ++written_;
  }
  const DischargeSpec& spec_;
  dem::Simulation& sim_;
  std::int64_t open_step_;
  std::int64_t every_steps_ = 0;
  int written_ = 0;
};

void analyse_profiles(const measure::ExitLineProbe& probe, double radius, DischargeResult& r) {
  r.profiles = probe.result();
  const auto& p = r.profiles;
  try {
    r.solid_fraction_fit =
        measure::fit_power_profile("phi(x) fit", p.occupancy_x_cm, p.occupancy_phi, radius);
  } catch (const measure::FitError& e) {
    r.solid_fraction_fit_error = e.what();
  }
  // v_z is negative (downward); the law is for the downward speed. Empty bins are left out.
  std::vector<double> x, speed;
  for (std::size_t k = 0; k < p.x_cm.size(); ++k) {
    if (p.counts[k] == 0) continue;
    x.push_back(p.x_cm[k]);
    speed.push_back(-p.vz_cm_s[k]);
  }
  try {
    r.velocity_fit = measure::fit_power_profile("v_z(x) fit", x, speed, radius);
    r.fluctuations = measure::velocity_fluctuations(p, *r.velocity_fit, radius);
  } catch (const measure::FitError& e) {
    (r.velocity_fit ? r.fluctuations_error : r.velocity_fit_error) = e.what();
  } catch (const std::invalid_argument& e) {
    r.fluctuations_error = e.what();
  }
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
  const std::int64_t settle_steps = sim.step_count();
  measure::FlowRateProbe probe(spec.flow, sim.constants().mass_g);
  const double radius = spec.simulation.silo.orifice_radius_cm;
  const double bead_d = spec.simulation.material.diameter_cm;
  measure::ExitLineProbe exit_line(spec.profiles, radius, bead_d);
  // The window of the measured blocks, in crossings: (first, last].
  const std::int64_t per = spec.flow.beads_per_block;
  const std::int64_t window_first = per * spec.flow.skip_blocks;
  const std::int64_t window_last = window_first + per * spec.flow.blocks;
  const std::int64_t frame_steps =
      std::max<std::int64_t>(1, std::llround(spec.profiles.frame_interval_s / dt));
  Snapshots snapshots(spec, sim);
  std::vector<dem::ExitCrossing> shifted;
  double last_crossing = 0.0;
  for (;;) {
    const bool in_window = probe.crossings() >= window_first && probe.crossings() < window_last;
    // In the window the chunks shrink to the frame interval, so that φ frames are evenly spaced.
    const std::int64_t to_frame = frame_steps - (sim.step_count() - settle_steps) % frame_steps;
    sim.advance(std::min(in_window ? to_frame : chunk, snapshots.steps_to_next()));
    const double t = sim.time_s() - t_open;
    snapshots.maybe_write();
    if (in_window && (sim.step_count() - settle_steps) % frame_steps == 0) {
      exit_line.add_frame(sim.centres_near_exit(0.5 * bead_d));
    }
    shifted = sim.take_crossings();
    for (auto& c : shifted) c.time_s -= t_open;
    if (!shifted.empty()) {
      last_crossing = shifted.back().time_s;
      obs.on_crossings(shifted);
      std::vector<dem::ExitCrossing> windowed;
      for (std::size_t k = 0; k < shifted.size(); ++k) {
        const std::int64_t ordinal = probe.crossings() + static_cast<std::int64_t>(k) + 1;
        if (ordinal > window_first && ordinal <= window_last) windowed.push_back(shifted[k]);
      }
      exit_line.add_crossings(windowed);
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
  result.snapshots_written = snapshots.written();
  analyse_profiles(exit_line, radius, result);
  result.crossings = probe.crossings();
  result.beads_reinjected = sim.beads_reinjected();
  result.steps = sim.step_count();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace siloflow::run
