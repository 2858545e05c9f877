#include "core/protocol/discharge.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/dem/simulation.h"
#include "core/dem/state_codec.h"
#include "core/measure/snapshot_writer.h"

namespace siloflow::protocol {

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

// Frames for OVITO at t = 0, every_s, 2·every_s, ... after the opening, and the walls once. A
// resumed run has written `written` frames already.
class Snapshots {
 public:
  Snapshots(const DischargeSpec& spec, dem::Simulation& sim, std::int64_t open_step, int written)
      : spec_(spec), sim_(sim), open_step_(open_step), written_(written) {
    if (spec.snapshots.every_s <= 0.0) return;
    every_steps_ =
        std::max<std::int64_t>(1, std::llround(spec.snapshots.every_s / sim.time_step_s()));
    std::filesystem::create_directories(spec.snapshots.directory);
    if (written_ > 0) return;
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

// The protocol's own state between two chunks, beside the engine's and the probes'.
struct ProtocolState {
  Phase phase = Phase::kSettling;
  SettleEnd settle_end = SettleEnd::kTimeLimit;
  double settle_time_s = 0.0;
  double settle_kinetic_energy_per_bead_erg = 0.0;
  double t_open_s = 0.0;
  std::int64_t open_step = 0;
  double last_crossing_s = 0.0;
  int snapshots_written = 0;
  std::int64_t beads_initial = 0;
  double wall_time_s = 0.0;  // spent before this attempt
};

constexpr std::uint32_t kCheckpointMagic = 0x53464443;  // "SFDC"
constexpr std::uint32_t kCheckpointVersion = 2;

// The protocol settings a checkpoint's probes and counters were made under (the engine checks its
// own configuration).
std::vector<double> protocol_signature(const DischargeSpec& spec) {
  return {double(spec.fill.bead_count),
          spec.fill.fill_height_cm,
          double(spec.simulation.seed),
          spec.settle.kinetic_energy_per_bead_erg,
          spec.settle.max_time_s,
          spec.settle.check_interval_s,
          double(spec.flow.beads_per_block),
          double(spec.flow.skip_blocks),
          double(spec.flow.blocks),
          double(spec.profiles.velocity_bins),
          double(spec.profiles.occupancy_bins),
          spec.profiles.frame_interval_s};
}

std::string save_run(const DischargeSpec& spec, const ProtocolState& st,
                     const measure::FlowRateProbe& flow, const measure::ExitLineProbe& exit_line,
                     const dem::Simulation& sim) {
  dem::StateWriter out;
  out.put(kCheckpointMagic);
  out.put(kCheckpointVersion);
  out.put_vector(protocol_signature(spec));
  // Field by field: the struct's padding bytes are not part of the state.
  out.put(st.phase);
  out.put(st.settle_end);
  out.put(st.settle_time_s);
  out.put(st.settle_kinetic_energy_per_bead_erg);
  out.put(st.t_open_s);
  out.put(st.open_step);
  out.put(st.last_crossing_s);
  out.put(st.snapshots_written);
  out.put(st.beads_initial);
  out.put(st.wall_time_s);
  flow.save(out);
  exit_line.save(out);
  sim.save_state(out);
  return out.take();
}

void restore_run(std::string_view bytes, const DischargeSpec& spec, ProtocolState& st,
                 measure::FlowRateProbe& flow, measure::ExitLineProbe& exit_line,
                 dem::Simulation& sim) {
  dem::StateReader in(bytes);
  if (in.get<std::uint32_t>() != kCheckpointMagic) dem::StateReader::fail("not a siloflow run");
  if (in.get<std::uint32_t>() != kCheckpointVersion) {
    dem::StateReader::fail("written by another siloflow version");
  }
  if (in.get_vector<double>() != protocol_signature(spec)) {
    throw dem::CheckpointError("checkpoint was saved by a run with another fill or probes");
  }
  st.phase = in.get<Phase>();
  st.settle_end = in.get<SettleEnd>();
  if ((st.phase != Phase::kSettling && st.phase != Phase::kDischarging) ||
      (st.settle_end != SettleEnd::kEnergyThreshold && st.settle_end != SettleEnd::kTimeLimit)) {
    dem::StateReader::fail("its protocol phase is unknown");
  }
  st.settle_time_s = in.get<double>();
  st.settle_kinetic_energy_per_bead_erg = in.get<double>();
  st.t_open_s = in.get<double>();
  st.open_step = in.get<std::int64_t>();
  st.last_crossing_s = in.get<double>();
  st.snapshots_written = in.get<int>();
  st.beads_initial = in.get<std::int64_t>();
  st.wall_time_s = in.get<double>();
  flow.restore(in);
  exit_line.restore(in);
  sim.restore_state(in);
}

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

DischargeResult run_discharge(const DischargeSpec& spec, int threads, DischargeObserver* observer,
                              std::string_view resume_from) {
  const auto errors = validate(spec);
  if (!errors.empty()) throw std::invalid_argument(errors.front().message());
  const auto started = std::chrono::steady_clock::now();
  auto wall_time = [&](const ProtocolState& st) {
    return st.wall_time_s +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  DischargeObserver quiet;
  DischargeObserver& obs = observer ? *observer : quiet;

  dem::Simulation sim(spec.simulation, dem::hexagonal_fill(spec.simulation, spec.fill), threads);
  const double dt = sim.time_step_s();
  const std::int64_t chunk = chunk_steps(dt);
  const double radius = spec.simulation.silo.orifice_radius_cm;
  const double bead_d = spec.simulation.material.diameter_cm;
  measure::FlowRateProbe probe(spec.flow, sim.constants().mass_g);
  measure::ExitLineProbe exit_line(spec.profiles, radius, bead_d);
  ProtocolState st;
  st.beads_initial = static_cast<std::int64_t>(sim.bead_count());
  if (!resume_from.empty()) restore_run(resume_from, spec, st, probe, exit_line, sim);
  // Checkpoints are taken only here, at the top of a chunk: the state is then exactly what the
  // next chunk starts from, in an uninterrupted run as in a resumed one.
  auto offer_checkpoint = [&] {
    if (!obs.checkpoint_due()) return;
    ProtocolState now = st;
    now.wall_time_s = wall_time(st);
    obs.on_checkpoint(
        {save_run(spec, now, probe, exit_line, sim), st.phase, sim.step_count(), sim.time_s()});
  };
  DischargeResult result{};
  result.beads_initial = st.beads_initial;
  result.threads = threads;
  result.time_step_s = dt;

  if (st.phase == Phase::kSettling) {
    // Settle, orifice closed.
    const std::int64_t check_steps =
        std::max<std::int64_t>(1, std::llround(spec.settle.check_interval_s / dt));
    const std::int64_t max_settle_steps = std::llround(spec.settle.max_time_s / dt);
    double ke = sim.kinetic_energy_erg() / static_cast<double>(sim.bead_count());
    while (sim.step_count() < max_settle_steps) {
      offer_checkpoint();
      if (obs.cancel_requested()) {
        result.settle_end = st.settle_end;
        result.end = DischargeEnd::kCancelled;
        result.steps = sim.step_count();
        result.wall_time_s = wall_time(st);
        return result;
      }
      sim.advance(std::min(check_steps, max_settle_steps - sim.step_count()));
      ke = sim.kinetic_energy_erg() / static_cast<double>(sim.bead_count());
      obs.on_progress({Phase::kSettling, sim.time_s(), spec.settle.max_time_s, st.beads_initial, ke,
                       0, spec.flow.blocks, 0.0, sim.step_count()});
      if (ke < spec.settle.kinetic_energy_per_bead_erg) {
        st.settle_end = SettleEnd::kEnergyThreshold;
        break;
      }
    }
    st.settle_time_s = sim.time_s();
    st.settle_kinetic_energy_per_bead_erg = ke;
    sim.take_crossings();  // none can happen with the orifice closed; start the count clean

    // Open; t = 0 at the opening.
    sim.set_orifice_open(true);
    st.t_open_s = sim.time_s();
    st.open_step = sim.step_count();
    st.phase = Phase::kDischarging;
  }
  result.settle_end = st.settle_end;
  result.settle_time_s = st.settle_time_s;
  result.settle_kinetic_energy_per_bead_erg = st.settle_kinetic_energy_per_bead_erg;

  // Discharge while the probes measure.
  // The window of the measured blocks, in crossings: (first, last].
  const std::int64_t per = spec.flow.beads_per_block;
  const std::int64_t window_first = per * spec.flow.skip_blocks;
  const std::int64_t window_last = window_first + per * spec.flow.blocks;
  const std::int64_t frame_steps =
      std::max<std::int64_t>(1, std::llround(spec.profiles.frame_interval_s / dt));
  Snapshots snapshots(spec, sim, st.open_step, st.snapshots_written);
  std::vector<dem::ExitCrossing> shifted;
  for (;;) {
    st.snapshots_written = snapshots.written();
    offer_checkpoint();
    const bool in_window = probe.crossings() >= window_first && probe.crossings() < window_last;
    // In the window the chunks shrink to the frame interval, so that φ frames are evenly spaced.
    const std::int64_t to_frame = frame_steps - (sim.step_count() - st.open_step) % frame_steps;
    sim.advance(std::min(in_window ? to_frame : chunk, snapshots.steps_to_next()));
    const double t = sim.time_s() - st.t_open_s;
    snapshots.maybe_write();
    if (in_window && (sim.step_count() - st.open_step) % frame_steps == 0) {
      exit_line.add_frame(sim.centres_near_exit(0.5 * bead_d));
    }
    shifted = sim.take_crossings();
    for (auto& c : shifted) c.time_s -= st.t_open_s;
    if (!shifted.empty()) {
      st.last_crossing_s = shifted.back().time_s;
      obs.on_crossings(shifted);
      std::vector<dem::ExitCrossing> windowed;
      for (std::size_t k = 0; k < shifted.size(); ++k) {
        const std::int64_t ordinal = probe.crossings() + static_cast<std::int64_t>(k) + 1;
        if (ordinal > window_first && ordinal <= window_last) windowed.push_back(shifted[k]);
      }
      exit_line.add_crossings(windowed);
      const auto blocks = probe.add(shifted);
      for (const auto& block : blocks) obs.on_block(block);
      if (!blocks.empty()) obs.on_profiles(exit_line.result());
    }
    const std::int64_t above = st.beads_initial + sim.beads_reinjected() - probe.crossings();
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
    if (t - st.last_crossing_s >= spec.limits.clog_time_s) {
      // The flow stopped with beads left. An arch holds beads over the orifice; a flat silo that
      // has run dry keeps only its dead zones, on the floor beside it.
      if (something_over_orifice(sim)) {
        result.end = DischargeEnd::kClogged;
        result.clog_time_s = st.last_crossing_s;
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
  result.discharge_time_s = sim.time_s() - st.t_open_s;
  result.flow = probe.result();
  result.snapshots_written = snapshots.written();
  analyse_profiles(exit_line, radius, result);
  result.crossings = probe.crossings();
  result.beads_reinjected = sim.beads_reinjected();
  result.steps = sim.step_count();
  result.wall_time_s = wall_time(st);
  return result;
}

}  // namespace siloflow::protocol
