// The engine's internals, shared by its translation units (the step, the neighbour list, the
// checkpoint codec). Not part of the public interface: include simulation.h.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/dem/force_kernels.h"
#include "core/dem/rng.h"
#include "core/dem/simulation.h"
#include "core/dem/thread_team.h"
#include "core/dem/vec3.h"

namespace siloflow::dem {
namespace detail {

constexpr std::uint32_t kNone = 0xffffffffu;
// Beads per chunk of a sweep: their pairs' loads (some 190 kB) stay in a core's L2 cache until the
// second half-kick sums them.
constexpr std::size_t kSweepChunk = 1024;

// An exit-line crossing seen in the first half of a step, completed once the step's final velocity
// is known.
struct PendingCrossing {
  std::uint32_t index;
  std::int64_t step;
  std::uint32_t sequence;
  std::int64_t bead_id;
  double t0_s, x_old, z_old, vx_old, vz_old;
};

struct FinishedCrossing {
  std::int64_t step;
  std::uint32_t sequence;
  ExitCrossing crossing;
};

// What one thread's drift found, for every thread to decide a later step by (Impl::body): the
// largest displacement since the list's positions and the largest in-plane speed of its beads, the
// largest overlap of the sweep before it (none for a call's first drift), and whether a bead left
// the domain.
struct DriftReport {
  double max_displacement2 = 0.0;  // cm²
  double max_speed2 = 0.0;         // cm²/s²
  double max_overlap = 0.0;        // cm
  bool bead_failed = false;
};
// A thread reads the others' reports of the drift before its last, and waits for them before its
// sweep: so no thread writes a report more than three drifts after one that another thread may
// still be reading, and four slots are never written while read.
constexpr std::size_t kReportRing = 4;

struct alignas(64) ThreadScratch {
  double max_overlap = 0.0;         // the largest in this call to advance, cm
  std::uint32_t bad_index = kNone;  // the first bead of this thread that left the domain or went
                                    // NaN in this call to advance
  // The crossings its last drift found among its beads, in bead order, to complete in its next
  // sweep; those it is completing, and their beads' state at the end of the step.
  std::vector<PendingCrossing> pending, watching;
  std::vector<FinishedCrossing> finished;
  std::vector<CrossingCandidate> candidates;
  std::array<Vec3, kWallKindCount + 1> wall_force{};  // last slot: the plates
  std::vector<std::uint32_t> watch_bead;
  std::vector<StepEnd> watched;
  // Its drifts' reports, slot drifts % kReportRing, each raised on Impl::reported once written.
  std::array<DriftReport, kReportRing> reports{};
  std::uint64_t drifts = 0;      // every thread drifts as often as the others
  std::uint64_t sweeps = 0;      // every thread sweeps as often as the others
  std::uint64_t busy_ticks = 0;  // in its sweeps since the last rebuild, waits left out
  // Its share of Impl::lay_out_pair_loads: one past the last bead its pairs reach, and the most
  // beads from an owner to its partner there; its slots for its head's and tail's pairs and for
  // its ring, and where they start; its beads near a wall and where they go in near_wall; the
  // pairs, in pair order, whose partner is one of its beads; and the most pairs a bead of its has.
  std::size_t reach = 0, span = 0;
  std::size_t fixed_slots = 0, ring_slots = 0, first_slot = 0;
  std::vector<std::uint32_t> near_wall, partnered;
  std::size_t near_wall_at = 0, widest = 0;
};

}  // namespace detail

struct Simulation::Impl {
  Impl(const SimulationConfig& cfg, int threads)
      : config(cfg),
        c(derive_contact_constants(cfg.material)),
        team(threads),
        tails_done(static_cast<std::size_t>(threads)),
        heads_done(static_cast<std::size_t>(threads)),
        reported(static_cast<std::size_t>(threads)),
        rng(cfg.seed) {}

  SimulationConfig config;
  ContactConstants c;
  ThreadTeam team;
  // Per thread, raised to its sweep count once its tail's pairs are done, and once its head is
  // kicked and drifted (Impl::sweep); and to its drift count once its report is written.
  std::vector<TeamSignal> tails_done, heads_done, reported;
  Rng rng;
  double dt = 0, half_dt = 0, inv_mass = 0, inv_inertia = 0, gap_cm = 0;
  double skin_cm = 0, cutoff2 = 0, removal_z = 0, walls_top = 0, x_limit = 0;
  double max_acceleration_cm_s2 = 0;  // a bound while no overlap exceeds its limit (Impl::setup)
  // The drift (by its number on every thread) whose positions the neighbour list was built at.
  std::int64_t list_drift = -1;
  bool open = false;
  bool walls_changed = true;
  bool rebuild_needed = true;
  std::vector<WallSegment> walls;
  std::int64_t step = 0;  // advanced only between team runs; threads count their own steps
  double time = 0.0;
  std::int64_t steps_done = 0;
  std::int64_t next_id = 0;
  std::int64_t rebuilds = 0, removed = 0, reinjected = 0;
  double last_max_overlap = 0.0;
  double insertion_z = 0.0;  // where reinjected beads come back
  std::atomic<bool> wall_overflow{false};
  std::vector<detail::ThreadScratch> scratch;
  std::vector<detail::PendingCrossing> pending;  // every thread's, gathered by a rebuild
  std::vector<ExitCrossing> crossings;           // not yet taken

  // Beads, structure of arrays, in cell order.
  std::size_t n = 0;
  std::vector<std::int64_t> id;
  std::vector<std::uint8_t> crossed;
  std::vector<MotionState> motion;                   // positions, and what the force loops read
  std::vector<double> vx, vy, vz, wx, wy, wz;        // v, ω: full step after a call to advance
  std::vector<double> fx, fy, fz, tx, ty, tz;        // force, torque: stored at the end of advance
  std::vector<double> x0, z0;                        // positions at the last rebuild
  std::vector<std::int8_t> wall_seg;                 // n × kWallSlots, −1 = empty
  std::vector<double> wall_xi;                       // n × kWallSlots × 3
  std::vector<std::uint32_t> near_wall;              // beads with a wall segment, in order
  std::vector<WallLoad> wall_load;                   // theirs in this step, in that order
  std::vector<double> plate_sx, plate_sy, plate_sz;  // the spring of the plate contact

  // Half neighbour list (CSR by owner) with each pair's spring and its last force and torque,
  // and each bead's pairs, owned or partnered.
  std::vector<std::uint32_t> pair_offset;
  PairArrays pairs;
  IncidenceTable incidences;
  // Where each pair's load goes (Impl::sweep): per thread, a ring for the pairs of the beads
  // between its head and its tail, reused chunk after chunk once no bead needs a record any more,
  // and a slot each for its head's and its tail's pairs; the last slot stays zero. A thread's head
  // is its beads that are partners of earlier threads' pairs; its tail, its last beads from the
  // first that owns a pair with a later thread's bead.
  std::vector<std::size_t> head_end, tail_begin;  // per thread
  std::vector<std::size_t> ring_begin, ring_end;  // per thread: its ring's slots
  std::vector<std::uint32_t> pair_slot;           // per pair

  // Rebuild scratch.
  std::vector<std::uint32_t> order, old_to_new, cell_of, cell_start, counts;
  // The list being replaced, by old index, for rebuild_fill to find each new pair's spring in:
  // swapped out of pair_offset and pairs, not copied.
  std::vector<std::uint32_t> last_pair_offset, last_partner;
  std::array<std::vector<double>, 3> last_spring;
  // One spare buffer per stride: permuting swaps buffers, and a shared spare would hand the
  // largest capacity to every array in turn.
  std::vector<double> tmp_d1, tmp_d9;
  std::vector<MotionState> tmp_motion;
  std::vector<std::int64_t> tmp_i64;
  std::vector<std::uint8_t> tmp_u8;
  std::vector<std::int8_t> tmp_i8;
  int grid_nx = 0, grid_nz = 0;
  double grid_x0 = 0, grid_z0 = 0, grid_inv = 0;

  std::vector<std::vector<double>*> per_bead_doubles() {
    return {&vx, &vy, &vz, &wx, &wy, &wz,       &fx,       &fy,      &fz,
            &tx, &ty, &tz, &x0, &z0, &plate_sx, &plate_sy, &plate_sz};
  }

  BeadArrays bead_arrays() {
    return {vx.data(), vy.data(), vz.data(),       wx.data(),       wy.data(),
            wz.data(), fx.data(), fy.data(),       fz.data(),       tx.data(),
            ty.data(), tz.data(), plate_sx.data(), plate_sy.data(), plate_sz.data(),
            x0.data(), z0.data(), crossed.data(),  motion.data()};
  }
  Domain drift_domain() const {
    return {x_limit, gap_cm, walls_top, half_dt * inv_mass, half_dt * inv_inertia};
  }

  // Each thread's beads: [range_start[t], range_start[t + 1]). Results do not depend on where the
  // ranges end, so they follow the threads' speeds (balance_ranges).
  std::vector<std::size_t> range_start;
  std::size_t begin(int t) const { return range_start[static_cast<std::size_t>(t)]; }
  std::size_t end(int t) const { return range_start[static_cast<std::size_t>(t) + 1]; }
  void split_evenly();
  void balance_ranges(std::size_t n_old);

  void setup(const std::vector<BeadState>& beads);
  void body(int tid, std::int64_t steps);
  void integrate_first(int tid, std::int64_t step_now);
  // The rest of the step, and the first half of next_step when there is one.
  void sweep(int tid, std::optional<std::int64_t> next_step);
  void pair_loads(int tid, std::size_t first_bead, std::size_t last_bead, double& max_overlap);
  void finish_range(detail::ThreadScratch& ts, std::size_t first, std::size_t last, bool drift,
                    DriftOutcome& out);
  double wall_forces(detail::ThreadScratch& ts, std::size_t first, std::size_t last);
  std::array<std::size_t, 2> near_wall_span(std::size_t first, std::size_t last) const;
  KickExtras kick_extras(std::size_t first, std::size_t last) const;
  // After a new list, on every thread: heads, rings, incidence table, near_wall.
  void lay_out_pair_loads(int tid);
  void lay_out_share(int tid);
  void assign_slots(int tid);
  void fill_incidences(int tid);
  // What every thread decides a step by, from every thread's report of the drift before the last
  // (Impl::body).
  struct StepFlags {
    bool run_failed = false, list_outdated = false;
  };
  StepFlags lagged_flags(int tid);
  detail::DriftReport drift_report(std::uint64_t drift) const;
  void start_bookkeeping(int tid, const DriftOutcome& out, std::int64_t step_now,
                         double sweep_overlap);
  void watch_crossings(int tid);
  void complete_crossings(int tid);
  bool rebuild(int tid);  // false, with nothing changed, where a bead has failed
  void take_pending(int tid);
  void rebuild_sort();    // serial: remove/reinject, cell sort, old → new map
  void keep_last_list();  // serial: the old list set aside, in O(1)
  std::array<double, 3> last_spring_of(std::uint32_t i, std::uint32_t j) const;
  void rebuild_permute(int tid);  // the beads into the new order
  template <typename Visit>
  void for_each_half_neighbour(std::size_t i, Visit visit) const;
  void rebuild_count(int tid);
  void rebuild_fill(int tid);
  void reinject_bead(std::uint32_t i);
  void wall_candidates(std::size_t i, bool keep_history);
  [[noreturn]] void fail_bad_bead(std::uint32_t index) const;
  std::vector<double> configuration_signature() const;      // checked when a state is restored
  std::pair<detail::DriftReport, bool> last_drift() const;  // for a checkpoint
  void set_last_drift(const detail::DriftReport& report, bool after_list);
};

}  // namespace siloflow::dem
