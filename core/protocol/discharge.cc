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
  double settle_max_bead_speed_cm_s = 0.0;
  double t_open_s = 0.0;
  std::int64_t open_step = 0;
  double last_crossing_s = 0.0;
  int snapshots_written = 0;
  std::int64_t beads_initial = 0;
  double wall_time_s = 0.0;  // spent before this attempt
};

constexpr std::uint32_t kCheckpointMagic = 0x53464443;  // "SFDC"
constexpr std::uint32_t kCheckpointVersion = 3;

// The protocol settings a checkpoint's probes and counters were made under (the engine checks its
// own configuration).
std::vector<double> protocol_signature(const DischargeSpec& spec) {
  return {double(spec.fill.bead_count), spec.fill.fill_height_cm, double(spec.simulation.seed),
          // settling
          spec.settle.kinetic_energy_per_bead_erg, spec.settle.max_bead_speed_cm_s,
          spec.settle.max_time_s, spec.settle.check_interval_s,
          // the probes
          double(spec.flow.beads_per_block), double(spec.flow.skip_blocks),
          double(spec.flow.blocks), double(spec.profiles.velocity_bins),
          double(spec.profiles.occupancy_bins), spec.profiles.frame_interval_s};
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
  out.put(st.settle_max_bead_speed_cm_s);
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
  st.settle_max_bead_speed_cm_s = in.get<double>();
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

// One run of the protocol, phase by phase: settle (orifice closed), open, then discharge chunk by
// chunk until an end condition holds, then the analysis of what the probes saw. The state a
// checkpoint saves is `st_` with the engine and the probes; everything else is derived from the
// spec, so a resumed Discharge continues the same trajectory.
class Discharge {
 public:
  Discharge(const DischargeSpec& spec, int threads, DischargeObserver& obs,
            std::string_view resume_from)
      : spec_(spec),
        obs_(obs),
        started_(std::chrono::steady_clock::now()),
        sim_(spec.simulation, dem::hexagonal_fill(spec.simulation, spec.fill), threads),
        dt_(sim_.time_step_s()),
        probe_(spec.flow, sim_.constants().mass_g),
        exit_line_(spec.profiles, spec.simulation.silo.orifice_radius_cm,
                   spec.simulation.material.diameter_cm) {
    st_.beads_initial = static_cast<std::int64_t>(sim_.bead_count());
    if (!resume_from.empty()) restore_run(resume_from, spec_, st_, probe_, exit_line_, sim_);
    result_.beads_initial = st_.beads_initial;
    result_.threads = threads;
    result_.time_step_s = dt_;
  }

  DischargeResult run() {
    if (st_.phase == Phase::kSettling) {
      if (!settle()) return cancelled_while_settling();
      open();
    }
    result_.settle_end = st_.settle_end;
    result_.settle_time_s = st_.settle_time_s;
    result_.settle_kinetic_energy_per_bead_erg = st_.settle_kinetic_energy_per_bead_erg;
    result_.settle_max_bead_speed_cm_s = st_.settle_max_bead_speed_cm_s;
    Snapshots snapshots(spec_, sim_, st_.open_step, st_.snapshots_written);
    std::optional<DischargeEnd> end;
    while (!end) {
      st_.snapshots_written = snapshots.written();
      offer_checkpoint();
      end = discharge_chunk(snapshots);
    }
    if (*end == DischargeEnd::kCancelled) {
      // The state now is the next chunk's start: a last checkpoint here loses nothing of a run
      // that is stopped, not cancelled (a worker told to stop resumes it elsewhere).
      st_.snapshots_written = snapshots.written();
      offer_checkpoint();
    }
    result_.end = *end;
    return finish(snapshots);
  }

 private:
  double wall_time_s() const {
    return st_.wall_time_s +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }

  // Checkpoints are taken only here, at the top of a chunk: the state is then exactly what the
  // next chunk starts from, in an uninterrupted run as in a resumed one.
  void offer_checkpoint() {
    if (!obs_.checkpoint_due()) return;
    ProtocolState now = st_;
    now.wall_time_s = wall_time_s();
    obs_.on_checkpoint({save_run(spec_, now, probe_, exit_line_, sim_), st_.phase,
                        sim_.step_count(), sim_.time_s()});
  }

  double kinetic_energy_per_bead_erg() const {
    return sim_.kinetic_energy_erg() /
           static_cast<double>(std::max<std::size_t>(1, sim_.bead_count()));
  }

  // Whether the bed is at rest by the spec's criteria: the mean kinetic energy per bead, and the
  // fastest bead when a speed is given.
  bool at_rest(double ke_per_bead_erg, double max_bead_speed_cm_s) const {
    const auto& c = spec_.settle;
    return ke_per_bead_erg < c.kinetic_energy_per_bead_erg &&
           (c.max_bead_speed_cm_s == 0.0 || max_bead_speed_cm_s < c.max_bead_speed_cm_s);
  }

  // Step 3: the orifice closed, until the bed is at rest (checked every check_interval_s) or the
  // settling time runs out. False when cancelled.
  bool settle() {
    const std::int64_t check_steps =
        std::max<std::int64_t>(1, std::llround(spec_.settle.check_interval_s / dt_));
    const std::int64_t max_settle_steps = std::llround(spec_.settle.max_time_s / dt_);
    double ke = kinetic_energy_per_bead_erg();
    double max_speed = sim_.max_bead_speed_cm_s();
    while (sim_.step_count() < max_settle_steps) {
      offer_checkpoint();
      if (obs_.cancel_requested()) return false;
      sim_.advance(std::min(check_steps, max_settle_steps - sim_.step_count()));
      ke = kinetic_energy_per_bead_erg();
      max_speed = sim_.max_bead_speed_cm_s();
      obs_.on_progress({Phase::kSettling, sim_.time_s(), spec_.settle.max_time_s, st_.beads_initial,
                        ke, 0, spec_.flow.blocks, 0.0, sim_.step_count()});
      if (at_rest(ke, max_speed)) {
        st_.settle_end = SettleEnd::kEnergyThreshold;
        break;
      }
    }
    st_.settle_time_s = sim_.time_s();
    st_.settle_kinetic_energy_per_bead_erg = ke;
    st_.settle_max_bead_speed_cm_s = max_speed;
    return true;
  }

  DischargeResult cancelled_while_settling() {
    result_.settle_end = st_.settle_end;
    result_.end = DischargeEnd::kCancelled;
    result_.steps = sim_.step_count();
    result_.wall_time_s = wall_time_s();
    return result_;
  }

  // Step 4: the orifice opens; t = 0 from here.
  void open() {
    sim_.take_crossings();  // none can happen with the orifice closed; start the count clean
    sim_.set_orifice_open(true);
    st_.t_open_s = sim_.time_s();
    st_.open_step = sim_.step_count();
    st_.phase = Phase::kDischarging;
  }

  // Step 5, one chunk: advance, let the probes see the crossings and the frame, tell the
  // observer, and say whether the discharge has ended.
  std::optional<DischargeEnd> discharge_chunk(Snapshots& snapshots) {
    const bool in_window = probe_.crossings() >= window_first_ && probe_.crossings() < window_last_;
    // In the window the chunks shrink to the frame interval, so that φ frames are evenly spaced.
    const std::int64_t to_frame = frame_steps_ - (sim_.step_count() - st_.open_step) % frame_steps_;
    sim_.advance(std::min(in_window ? to_frame : chunk_steps_, snapshots.steps_to_next()));
    const double t = sim_.time_s() - st_.t_open_s;
    snapshots.maybe_write();
    if (in_window && (sim_.step_count() - st_.open_step) % frame_steps_ == 0) {
      exit_line_.add_frame(sim_.centres_near_exit(0.5 * spec_.simulation.material.diameter_cm));
    }
    auto crossings = sim_.take_crossings();
    for (auto& c : crossings) c.time_s -= st_.t_open_s;
    if (!crossings.empty()) {
      st_.last_crossing_s = crossings.back().time_s;
      obs_.on_crossings(crossings);
      std::vector<dem::ExitCrossing> windowed;
      for (std::size_t k = 0; k < crossings.size(); ++k) {
        const std::int64_t ordinal = probe_.crossings() + static_cast<std::int64_t>(k) + 1;
        if (ordinal > window_first_ && ordinal <= window_last_) windowed.push_back(crossings[k]);
      }
      exit_line_.add_crossings(windowed);
      const auto blocks = probe_.add(crossings);
      for (const auto& block : blocks) obs_.on_block(block);
      if (!blocks.empty()) obs_.on_profiles(exit_line_.result());
    }
    const std::int64_t above = st_.beads_initial + sim_.beads_reinjected() - probe_.crossings();
    obs_.on_progress({Phase::kDischarging, t, spec_.limits.max_time_s, above,
                      kinetic_energy_per_bead_erg(),
                      static_cast<int>(probe_.result().blocks.size()), spec_.flow.blocks,
                      probe_.current_rate_beads_per_s().value_or(0.0), sim_.step_count()});
    result_.beads_above_exit = above;
    return end_reason(t, above);
  }

  // The end conditions, in the order they are checked.
  std::optional<DischargeEnd> end_reason(double t, std::int64_t above) {
    if (probe_.complete() && spec_.limits.stop_when_measured) return DischargeEnd::kMeasured;
    if (above <= 0) return DischargeEnd::kEmptied;
    if (t - st_.last_crossing_s >= spec_.limits.clog_time_s) {
      // The flow stopped with beads left. An arch holds beads over the orifice; a flat silo that
      // has run dry keeps only its dead zones, on the floor beside it.
      if (!something_over_orifice(sim_)) return DischargeEnd::kEmptied;
      result_.clog_time_s = st_.last_crossing_s;
      return DischargeEnd::kClogged;
    }
    if (t >= spec_.limits.max_time_s) {
      return probe_.complete() ? DischargeEnd::kMeasured : DischargeEnd::kTimeLimit;
    }
    if (obs_.cancel_requested()) return DischargeEnd::kCancelled;
    return std::nullopt;
  }

  DischargeResult finish(const Snapshots& snapshots) {
    result_.discharge_time_s = sim_.time_s() - st_.t_open_s;
    result_.flow = probe_.result();
    result_.snapshots_written = snapshots.written();
    analyse_profiles(exit_line_, spec_.simulation.silo.orifice_radius_cm, result_);
    result_.crossings = probe_.crossings();
    result_.beads_reinjected = sim_.beads_reinjected();
    result_.steps = sim_.step_count();
    result_.wall_time_s = wall_time_s();
    return result_;
  }

  const DischargeSpec& spec_;
  DischargeObserver& obs_;
  const std::chrono::steady_clock::time_point started_;
  dem::Simulation sim_;
  const double dt_;
  const std::int64_t chunk_steps_ = chunk_steps(dt_);
  // The window of the measured blocks, in crossings: (first, last].
  const std::int64_t window_first_ =
      std::int64_t{spec_.flow.beads_per_block} * spec_.flow.skip_blocks;
  const std::int64_t window_last_ =
      window_first_ + std::int64_t{spec_.flow.beads_per_block} * spec_.flow.blocks;
  // Steps between φ frames.
  const std::int64_t frame_steps_ =
      std::max<std::int64_t>(1, std::llround(spec_.profiles.frame_interval_s / dt_));
  measure::FlowRateProbe probe_;
  measure::ExitLineProbe exit_line_;
  ProtocolState st_;
  DischargeResult result_{};
};

}  // namespace

DischargeResult run_discharge(const DischargeSpec& spec, int threads, DischargeObserver* observer,
                              std::string_view resume_from) {
  const auto errors = validate(spec);
  if (!errors.empty()) throw std::invalid_argument(errors.front().message());
  DischargeObserver quiet;
  return Discharge(spec, threads, observer ? *observer : quiet, resume_from).run();
}

}  // namespace siloflow::protocol
