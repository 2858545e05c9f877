#include "core/dem/simulation.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>

#include "core/dem/contact_law.h"
#include "core/dem/kernel_isa.h"
#include "core/dem/simulation_impl.h"

namespace siloflow::dem {

using namespace detail;

void Simulation::Impl::setup(const std::vector<BeadState>& beads) {
  const double d = c.diameter_cm;
  dt = resolved_time_step_s(config);
  half_dt = 0.5 * dt;
  inv_mass = 1.0 / c.mass_g;
  inv_inertia = 1.0 / c.inertia_g_cm2;
  gap_cm = config.silo.gap_over_d * d;
  skin_cm = config.numerics.skin_over_d * d;
  cutoff2 = (d + skin_cm) * (d + skin_cm);
  removal_z = -config.numerics.removal_depth_over_d * d;
  // A bound on a bead's acceleration while the run is valid: nine contacts (six beads around it
  // in the layer, a plate and two walls) at the overlap bound, each counted at twice its spring's
  // force for the dashpot and the friction, and the weight (Impl::lagged_flags).
  max_acceleration_cm_s2 =
      9.0 * 2.0 * c.kn_g_s2 * config.numerics.max_overlap_over_d * d / c.mass_g + kGravity_cm_s2;
  x_limit = 0.5 * config.silo.width_cm + c.radius_cm;
  double top = hopper_height_cm(config.silo);
  for (const auto& b : beads) top = std::max(top, b.z);
  walls_top = top + config.silo.width_cm + 10.0;
  walls = build_walls(config.silo, open, walls_top);
  scratch.resize(static_cast<std::size_t>(team.size()));

  n = beads.size();
  split_evenly();
  id.resize(n);
  crossed.assign(n, 0);
  for (auto* f : per_bead_doubles()) f->assign(n, 0.0);
  motion.assign(n, MotionState{});
  wall_seg.assign(n * kWallSlots, -1);
  wall_xi.assign(n * kWallSlots * 3, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const BeadState& b = beads[i];
    id[i] = b.id;
    next_id = std::max(next_id, b.id + 1);
    motion[i] = {b.x, b.y, b.z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // velocities: the first drift's
    vx[i] = b.vx, vy[i] = b.vy, vz[i] = b.vz;
    wx[i] = b.wx, wy[i] = b.wy, wz[i] = b.wz;
    fz[i] = -c.mass_g * kGravity_cm_s2;  // the first half-kick sees gravity only
    if (!(std::fabs(b.x) <= x_limit && b.y >= 0 && b.y <= gap_cm && b.z <= walls_top)) {
      std::ostringstream s;
      s << "bead " << b.id << " starts outside the silo at (" << b.x << ", " << b.y << ", " << b.z
        << ") cm";
      throw SimulationError(s.str());
    }
  }
  pair_offset.assign(n + 1, 0);
}

void Simulation::Impl::fail_bad_bead(std::uint32_t index) const {
  std::ostringstream s;
  s.precision(6);
  const MotionState& m = motion[index];
  s << "numerical failure at t = " << time << " s (step " << step << "): bead " << id[index]
    << " is at (" << m.x << ", " << m.y << ", " << m.z
    << ") cm, outside the silo (|x| <= " << x_limit << ", 0 <= y <= " << gap_cm
    << ", z <= " << walls_top << ") or not finite; try a smaller time step";
  throw SimulationError(s.str());
}

// --- the step ---------------------------------------------------------------------------------

void Simulation::Impl::split_evenly() {
  const int nt = team.size();
  range_start.resize(static_cast<std::size_t>(nt) + 1);
  for (int t = 0; t <= nt; ++t)
    range_start[static_cast<std::size_t>(t)] = ThreadTeam::begin(n, t, nt);
}

// At a rebuild, from the old ranges and the threads' busy time since the last one: each thread's
// beads per tick, and new ranges in proportion. The threads of a shared machine do not run equally
// fast (on the 2 vCPU Zen 5 machine one thread's kernels took 14 % longer than the other's for the
// same work, and the faster one waited: bench/RESULTS.md). Halfway towards that split each time,
// so that one noisy interval cannot swing it, and never under a quarter of an even share.
void Simulation::Impl::balance_ranges(std::size_t n_old) {
  const std::size_t nt = scratch.size();
  std::vector<double> share(nt);
  double speeds = 0.0;
  bool measured = true;
  for (std::size_t t = 0; t < nt; ++t) {
    const double beads = static_cast<double>(range_start[t + 1] - range_start[t]);
    measured = measured && scratch[t].busy_ticks > 0 && beads > 0.0;
    share[t] = measured ? beads / static_cast<double>(scratch[t].busy_ticks) : 0.0;
    speeds += share[t];
  }
  const double even = 1.0 / static_cast<double>(nt);
  double total = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const double now = static_cast<double>(range_start[t + 1] - range_start[t]) /
                       static_cast<double>(std::max<std::size_t>(1, n_old));
    share[t] = std::max(0.25 * even, 0.5 * (now + (measured ? share[t] / speeds : even)));
    total += share[t];
    scratch[t].busy_ticks = 0;
  }
  double start = 0.0;
  for (std::size_t t = 0; t + 1 < nt; ++t) {
    start += share[t] / total;
    range_start[t + 1] = std::min(n, static_cast<std::size_t>(start * static_cast<double>(n)));
  }
  range_start[nt] = n;
}

// The first half-kick and the drift (force_kernels.h); then this thread's exit-line crossings, to
// complete once the step's final velocity is known.
void Simulation::Impl::integrate_first(int tid, std::int64_t step_now) {
  ThreadScratch& ts = scratch[static_cast<std::size_t>(tid)];
  const DriftOutcome out =
      drift(dt, drift_domain(), bead_arrays(), begin(tid), end(tid), ts.candidates);
  start_bookkeeping(tid, out, step_now, 0.0);
}

// The pairs, walls and plates of the step now, its second half-kick and, when there is a next step,
// its first half, chunk by chunk: a chunk's pair loads are summed while they are still in cache,
// and their ring of slots is reused by the chunks after, so that they never travel to memory. A
// chunk can be finished as soon as its pairs are, since a bead's pairs are the ones it owns and the
// ones owned by beads before it.
// Where threads meet, nothing waits for a whole sweep. The head of a thread's range (the beads that
// are partners of earlier threads' pairs) and its tail (the beads whose pairs reach later threads'
// heads) have their pairs done first, and the thread says so; it then waits for the earlier
// threads' tails, finishes its head and says so, and goes on through the rest of its beads. A
// thread's next sweep begins once the later threads have finished their heads of this one: their
// beads have moved, and their kicks have read its tail's loads. So a thread is at most one sweep
// ahead of the next, and a slow stretch of one thread is taken up by that slack, where a barrier at
// every step made the other wait (bench/RESULTS.md).
void Simulation::Impl::sweep(int tid, std::optional<std::int64_t> next_step) {
  ThreadScratch& ts = scratch[static_cast<std::size_t>(tid)];
  const auto t = static_cast<std::size_t>(tid), nt = scratch.size();
  const std::size_t b = begin(tid), h = head_end[t], tail = tail_begin[t], e = end(tid);
  const bool drift = next_step.has_value();
  watch_crossings(tid);
  ts.wall_force.fill(Vec3{});
  double max_overlap = 0.0;
  DriftOutcome out;
  const std::uint64_t started = tick_count();
  for (std::size_t later = t + 1; later < nt; ++later) heads_done[later].wait_for(ts.sweeps);
  std::uint64_t waits = tick_count() - started;
  ++ts.sweeps;
  pair_loads(tid, b, h, max_overlap);
  pair_loads(tid, tail, e, max_overlap);
  tails_done[t].raise(ts.sweeps);
  const std::uint64_t waited = tick_count();
  for (std::size_t earlier = 0; earlier < t; ++earlier) tails_done[earlier].wait_for(ts.sweeps);
  waits += tick_count() - waited;
  max_overlap = std::max(max_overlap, wall_forces(ts, b, h));
  finish_range(ts, b, h, drift, out);
  heads_done[t].raise(ts.sweeps);
  for (std::size_t c0 = h; c0 < e; c0 += kSweepChunk) {
    const std::size_t c1 = std::min(c0 + kSweepChunk, e);
    if (c0 < tail) pair_loads(tid, c0, std::min(c1, tail), max_overlap);
    max_overlap = std::max(max_overlap, wall_forces(ts, c0, c1));
    finish_range(ts, c0, c1, drift, out);
  }
  ts.wall_force[kWallKindCount] = {out.plate_load[0], out.plate_load[1], out.plate_load[2]};
  max_overlap = std::max(max_overlap, out.max_overlap);
  ts.max_overlap = std::max(ts.max_overlap, max_overlap);
  complete_crossings(tid);
  ts.busy_ticks += (tick_count() - started) - waits;
  if (!drift) return;
  // The head's crossings were found first: back to bead order.
  std::sort(
      ts.candidates.begin(), ts.candidates.end(),
      [](const CrossingCandidate& p, const CrossingCandidate& q) { return p.index < q.index; });
  start_bookkeeping(tid, out, *next_step, max_overlap);
}

// The pairs owned by beads [first, last) through the lane kernel, in runs of consecutive slots:
// a head's slots are consecutive, a ring's up to its end, where it wraps (at most once in a run).
// The runs' lengths are computed, not found by comparing every pair's slot with the last: that
// scan was 5 % of a step (perf, standard bed, one thread, AVX-512 Zen 5).
void Simulation::Impl::pair_loads(int tid, std::size_t first, std::size_t last,
                                  double& max_overlap) {
  const auto t = static_cast<std::size_t>(tid);
  const std::size_t end_pair = pair_offset[last];
  for (std::size_t p = pair_offset[first]; p < end_pair;) {
    const std::size_t slot = pair_slot[p];
    const std::size_t run =
        slot < ring_begin[t] ? end_pair - p : std::min(end_pair - p, ring_end[t] - slot);
    max_overlap = std::max(max_overlap, pair_forces(c, dt, motion.data(), pairs, p, p + run,
                                                    pairs.load.data() + slot));
    p += run;
  }
}

// Beads [first, last) of a sweep: their plates and the second half-kick, with the first half of
// the next step when `drift`; the watched beads' end of step, and the outcome merged into `out`.
void Simulation::Impl::finish_range(ThreadScratch& ts, std::size_t first, std::size_t last,
                                    bool drift, DriftOutcome& out) {
  if (first >= last) return;
  const auto from = std::lower_bound(ts.watch_bead.begin(), ts.watch_bead.end(), first);
  const auto to = std::lower_bound(from, ts.watch_bead.end(), last);
  const auto offset = from - ts.watch_bead.begin();
  const Watch watch{ts.watch_bead.data() + offset, static_cast<std::size_t>(to - from),
                    ts.watched.data() + offset};
  const KickExtras extras = kick_extras(first, last);
  const DriftOutcome part =
      drift ? kick_and_drift(c, dt, drift_domain(), bead_arrays(), pairs, incidences, extras, first,
                             last, watch, ts.candidates)
            : second_half_kick(c, dt, drift_domain(), bead_arrays(), pairs, incidences, extras,
                               first, last, watch);
  out.max_displacement2 = std::max(out.max_displacement2, part.max_displacement2);
  out.max_speed2 = std::max(out.max_speed2, part.max_speed2);
  out.max_overlap = std::max(out.max_overlap, part.max_overlap);
  for (std::size_t k = 0; k < 3; ++k) out.plate_load[k] += part.plate_load[k];
  if (part.first_outside && (!out.first_outside || *part.first_outside < *out.first_outside)) {
    out.first_outside = part.first_outside;
  }
}

// Where the beads near a wall in [first, last) are in near_wall (and wall_load): from, count.
std::array<std::size_t, 2> Simulation::Impl::near_wall_span(std::size_t first,
                                                            std::size_t last) const {
  const auto from = std::lower_bound(near_wall.begin(), near_wall.end(), first);
  const auto to = std::lower_bound(from, near_wall.end(), last);
  return {static_cast<std::size_t>(from - near_wall.begin()), static_cast<std::size_t>(to - from)};
}

// The walls' loads of the beads near one in [first, last), and the weight.
KickExtras Simulation::Impl::kick_extras(std::size_t first, std::size_t last) const {
  const auto [from, count] = near_wall_span(first, last);
  return {near_wall.data() + from, wall_load.data() + from, count, c.mass_g * kGravity_cm_s2};
}

// After a new list: each thread's head and tail, the slot of every pair's load, the incidence table
// that reads them, and the beads near a wall. A thread's ring holds as many loads as are written,
// in its sweep, between a load and the last time a bead reads it: the bead's chunk. Every thread
// lays out its own beads and pairs, between three barriers (done by thread 0 alone, it took 2 % of
// its time in a flowing paper bed on two threads, as long a wait for the other: bench/RESULTS.md).
void Simulation::Impl::lay_out_pair_loads(int tid) {
  ThreadScratch& ts = scratch[static_cast<std::size_t>(tid)];
  const std::size_t b = begin(tid), e = end(tid);
  ts.reach = b, ts.span = 0;
  for (std::size_t i = b; i < e; ++i) {
    for (std::size_t p = pair_offset[i]; p < pair_offset[i + 1]; ++p) {
      ts.reach = std::max<std::size_t>(ts.reach, pairs.partner[p] + 1);
      ts.span = std::max<std::size_t>(ts.span, pairs.partner[p] - i);
    }
  }
  ts.near_wall.clear();
  for (std::size_t i = b; i < e; ++i) {
    if (wall_seg[i * kWallSlots] >= 0) ts.near_wall.push_back(static_cast<std::uint32_t>(i));
  }
  team.barrier([&] {
    const auto nt = static_cast<std::size_t>(team.size());
    head_end.resize(nt), tail_begin.resize(nt), ring_begin.resize(nt), ring_end.resize(nt);
    pair_slot.resize(pairs.size());
    counts.resize(n);
  });
  lay_out_share(tid);
  team.barrier([&] {  // every thread's slots and walls placed after the earlier threads'
    std::size_t next = 0, walls_near = 0;
    incidences.width = 0;
    for (std::size_t t = 0; t < scratch.size(); ++t) {
      ThreadScratch& s = scratch[t];
      s.first_slot = next;
      ring_begin[t] = next + s.fixed_slots;
      ring_end[t] = next = ring_begin[t] + s.ring_slots;
      s.near_wall_at = walls_near;
      walls_near += s.near_wall.size();
      incidences.width = std::max(incidences.width, s.widest);
    }
    pairs.load.assign(next + 1, PairLoad{});  // the last one stays zero
    near_wall.resize(walls_near);
    wall_load.assign(walls_near, WallLoad{});
    incidences.entry.resize(n * incidences.width);
  });
  assign_slots(tid);
  team.barrier();  // a bead's partnered pairs may be an earlier thread's
  fill_incidences(tid);
}

// This thread's head (up to the last bead an earlier thread's pair reaches) and tail, its ring's
// size, and its beads' pairs: the partnered ones found and counted with the owned ones.
void Simulation::Impl::lay_out_share(int tid) {
  const auto t = static_cast<std::size_t>(tid);
  ThreadScratch& ts = scratch[t];
  const std::size_t b = begin(tid), e = end(tid);
  // From: the first bead whose pairs may reach this range, no further back than the longest reach
  // of an earlier thread's pair (some 700 beads in the paper bed, a row of cells).
  std::size_t h = b, span = 0;
  for (std::size_t earlier = 0; earlier < t; ++earlier) {
    h = std::max(h, scratch[earlier].reach);
    span = std::max(span, scratch[earlier].span);
  }
  const std::size_t from = b - std::min(b, span);
  h = head_end[t] = std::min(h, e);
  // Pairs come by owner: the first to reach past the range has the tail's first bead.
  std::size_t tail = e;
  for (std::size_t p = pair_offset[h]; p < pair_offset[e]; ++p) {
    if (pairs.partner[p] >= e) {
      tail = pairs.owner[p];
      break;
    }
  }
  tail_begin[t] = tail;
  // The ring's pairs reach no bead past the range: those are the tail's.
  const auto written_by_then = [&](std::size_t bead) {
    const std::size_t chunk_end = std::min(h + ((bead - h) / kSweepChunk + 1) * kSweepChunk, e);
    return static_cast<std::size_t>(pair_offset[std::min(chunk_end, tail)]);
  };
  std::size_t size = 0;
  for (std::size_t p = pair_offset[h]; p < pair_offset[tail]; ++p) {
    size = std::max(
        {size, written_by_then(pairs.owner[p]) - p, written_by_then(pairs.partner[p]) - p});
  }
  ts.ring_slots = size;
  ts.fixed_slots = (pair_offset[h] - pair_offset[b]) + (pair_offset[e] - pair_offset[tail]);
  for (std::size_t i = b; i < e; ++i) counts[i] = pair_offset[i + 1] - pair_offset[i];
  ts.partnered.clear();
  for (std::size_t p = pair_offset[from]; p < pair_offset[e]; ++p) {
    const std::uint32_t j = pairs.partner[p];
    if (j >= b && j < e) ts.partnered.push_back(static_cast<std::uint32_t>(p)), ++counts[j];
  }
  ts.widest = 0;
  for (std::size_t i = b; i < e; ++i) ts.widest = std::max<std::size_t>(ts.widest, counts[i]);
}

// The slots of this thread's pairs: its head's and its tail's in turn, then its ring's, reused
// round; and its beads near a wall into near_wall.
void Simulation::Impl::assign_slots(int tid) {
  const auto t = static_cast<std::size_t>(tid);
  ThreadScratch& ts = scratch[t];
  const std::size_t b = begin(tid), h = head_end[t], tail = tail_begin[t], e = end(tid);
  std::size_t next = ts.first_slot;
  for (const auto [from, to] : {std::array{b, h}, std::array{tail, e}}) {
    for (std::size_t p = pair_offset[from]; p < pair_offset[to]; ++p) {
      pair_slot[p] = static_cast<std::uint32_t>(next++);
    }
  }
  const std::size_t first = pair_offset[h], last = pair_offset[tail];
  for (std::size_t p = first; p < last; ++p) {
    pair_slot[p] = static_cast<std::uint32_t>(ring_begin[t] + (p - first) % ts.ring_slots);
  }
  std::copy(ts.near_wall.begin(), ts.near_wall.end(), near_wall.begin() + ts.near_wall_at);
}

// This thread's rows of the incidence table (force_kernels.h): a bead's owned pairs first, in pair
// order, then the ones it is the partner of, in pair order, then the zero slot.
void Simulation::Impl::fill_incidences(int tid) {
  const ThreadScratch& ts = scratch[static_cast<std::size_t>(tid)];
  const std::size_t b = begin(tid), e = end(tid), width = incidences.width;
  std::uint32_t* entry = incidences.entry.data();
  for (std::size_t i = b; i < e; ++i) {
    counts[i] = 0;
    for (std::size_t p = pair_offset[i]; p < pair_offset[i + 1]; ++p) {
      entry[i * width + counts[i]++] = IncidenceTable::owned(pair_slot[p]);
    }
  }
  for (const std::uint32_t p : ts.partnered) {
    const std::uint32_t j = pairs.partner[p];
    entry[j * width + counts[j]++] = IncidenceTable::partnered(pair_slot[p]);
  }
  const std::uint32_t zero = IncidenceTable::owned(pairs.load.size() - 1);
  for (std::size_t i = b; i < e; ++i) {
    std::fill(entry + i * width + counts[i], entry + (i + 1) * width, zero);
  }
}

// What the first half of a step found: its report, for every thread to read before a later sweep,
// and the beads that crossed the exit line, to complete at the end of the step. A crossing's
// sequence is its bead's place in the step now: the crossings of a step come out in bead order
// whichever thread found them.
void Simulation::Impl::start_bookkeeping(int tid, const DriftOutcome& out, std::int64_t step_now,
                                         double sweep_overlap) {
  const auto t = static_cast<std::size_t>(tid);
  ThreadScratch& ts = scratch[t];
  if (out.first_outside && ts.bad_index == kNone) {
    ts.bad_index = static_cast<std::uint32_t>(*out.first_outside);
  }
  ts.reports[ts.drifts % kReportRing] = {out.max_displacement2, out.max_speed2, sweep_overlap,
                                         out.first_outside.has_value()};
  reported[t].raise(++ts.drifts);
  ts.pending.clear();
  const double t_now = static_cast<double>(step_now) * dt;
  for (const CrossingCandidate& k : ts.candidates) {
    crossed[k.index] = 1;
    ts.pending.push_back(
        {k.index, step_now, k.index, id[k.index], t_now, k.x_old, k.z_old, k.vx_old, k.vz_old});
  }
  ts.candidates.clear();
}

// The walls of beads [b, e), which few beads touch: each touching segment's force and torque into
// the bead's wall load, for the kick to add; their load to the thread's wall forces. Returns the
// largest overlap.
double Simulation::Impl::wall_forces(ThreadScratch& ts, std::size_t b, std::size_t e) {
  double max_overlap = 0.0;
  const double rad = c.radius_cm, mu = c.friction;
  // Only the few beads near a wall (some 3 %), not a scan of every bead's segments: that was a
  // third of this function's time.
  const auto [from, count] = near_wall_span(b, e);
  for (std::size_t at = from; at < from + count; ++at) {
    const std::size_t i = near_wall[at];
    const MotionState& mi = motion[i];
    const Vec3 ri{mi.x, mi.y, mi.z}, vi{mi.vx, mi.vy, mi.vz}, wi{mi.wx, mi.wy, mi.wz};
    WallLoad& out = wall_load[at];
    out.count = 0;
    for (int k = 0; k < kWallSlots; ++k) {
      const int seg = wall_seg[i * kWallSlots + static_cast<std::size_t>(k)];
      if (seg < 0) break;
      double* wxi = &wall_xi[(i * kWallSlots + static_cast<std::size_t>(k)) * 3];
      const WallSegment& w = walls[static_cast<std::size_t>(seg)];
      const double ex = w.bx_cm - w.ax_cm, ez = w.bz_cm - w.az_cm;
      const double t = ((ri.x - w.ax_cm) * ex + (ri.z - w.az_cm) * ez) / (ex * ex + ez * ez);
      double cx, cz;
      bool touch = true;
      if (t < 0.0) {
        touch = w.a_is_edge;
        cx = w.ax_cm, cz = w.az_cm;
      } else if (t > 1.0) {
        touch = w.b_is_edge;
        cx = w.bx_cm, cz = w.bz_cm;
      } else {
        cx = w.ax_cm + t * ex, cz = w.az_cm + t * ez;
      }
      const double ddx = ri.x - cx, ddz = ri.z - cz;
      const double dist2 = ddx * ddx + ddz * ddz;
      if (!touch || dist2 >= rad * rad) {
        wxi[0] = wxi[1] = wxi[2] = 0.0;
        continue;
      }
      const double dist = std::sqrt(dist2);
      const Vec3 nrm{ddx / dist, 0.0, ddz / dist};
      const double overlap = rad - dist;
      max_overlap = std::max(max_overlap, overlap);
      Vec3 s{wxi[0], wxi[1], wxi[2]};
      const ContactForce f = contact_force(c, nrm, overlap, vi - rad * cross(wi, nrm), s, mu, dt);
      wxi[0] = s.x, wxi[1] = s.y, wxi[2] = s.z;
      const Vec3 torque = rad * cross(f.tangential, nrm);
      double* force_out = out.force[out.count];
      double* torque_out = out.torque[out.count];
      force_out[0] = f.force.x, force_out[1] = f.force.y, force_out[2] = f.force.z;
      torque_out[0] = torque.x, torque_out[1] = torque.y, torque_out[2] = torque.z;
      ++out.count;
      Vec3& load = ts.wall_force[static_cast<std::size_t>(w.kind)];
      load = load - f.force;
    }
  }
  return max_overlap;
}

// The crossings this thread found in its last drift, to complete in this sweep.
void Simulation::Impl::watch_crossings(int tid) {
  ThreadScratch& ts = scratch[static_cast<std::size_t>(tid)];
  ts.watching.swap(ts.pending);
  ts.pending.clear();
  ts.watch_bead.clear();
  for (const PendingCrossing& pc : ts.watching) ts.watch_bead.push_back(pc.index);
  ts.watched.resize(ts.watch_bead.size());
}

// The exact crossing time for a constant acceleration over the step, and the velocity and
// position there (exact for free fall).
void Simulation::Impl::complete_crossings(int tid) {
  ThreadScratch& ts = scratch[static_cast<std::size_t>(tid)];
  for (std::size_t k = 0; k < ts.watching.size(); ++k) {
    const PendingCrossing& pc = ts.watching[k];
    const StepEnd& end = ts.watched[k];
    const double az = (end.vz - pc.vz_old) / dt, ax = (end.vx - pc.vx_old) / dt;
    double tau = -1.0;
    const double disc = pc.vz_old * pc.vz_old - 2.0 * az * pc.z_old;
    if (az != 0.0 && disc >= 0.0) {
      // Roots of z_old + v τ + a τ²/2 = 0, computed without cancellation.
      const double q = -0.5 * (pc.vz_old - std::sqrt(disc));
      const double r1 = q / (0.5 * az), r2 = q != 0.0 ? pc.z_old / q : -1.0;
      for (double r : {r1, r2}) {
        if (r >= 0.0 && r <= dt * (1.0 + 1e-9) && (tau < 0.0 || r < tau)) tau = r;
      }
    }
    if (tau < 0.0) tau = dt * pc.z_old / (pc.z_old - end.z);  // linear fallback
    ExitCrossing ec;
    ec.time_s = pc.t0_s + tau;
    ec.bead_id = pc.bead_id;
    ec.x_cm = pc.x_old + pc.vx_old * tau + 0.5 * ax * tau * tau;
    ec.vx_cm_s = pc.vx_old + ax * tau;
    ec.vz_cm_s = pc.vz_old + az * tau;
    ts.finished.push_back({pc.step, pc.sequence, ec});
  }
}

// Every thread's report of drift number `drift`, once written, reduced.
DriftReport Simulation::Impl::drift_report(std::uint64_t drift) const {
  DriftReport r;
  for (std::size_t t = 0; t < scratch.size(); ++t) {
    reported[t].wait_for(drift + 1);
    const DriftReport& q = scratch[t].reports[drift % kReportRing];
    r.max_displacement2 = std::max(r.max_displacement2, q.max_displacement2);
    r.max_speed2 = std::max(r.max_speed2, q.max_speed2);
    r.max_overlap = std::max(r.max_overlap, q.max_overlap);
    r.bead_failed = r.bead_failed || q.bead_failed;
  }
  return r;
}

// Every thread's report of the drift before its last, waited for: a step is decided by the
// positions one drift back, so that no thread waits at a barrier for the others' last drift. The
// list is out of date where a bead may now be half the skin from where it was listed: the report's
// displacement, and one more drift at its largest speed with a step's worth of the largest
// acceleration a valid run allows. A run has failed where a bead left the domain or an overlap
// exceeded its bound. Every thread reads the same reports and so takes the same branch.
Simulation::Impl::StepFlags Simulation::Impl::lagged_flags(int tid) {
  const std::uint64_t drifts = scratch[static_cast<std::size_t>(tid)].drifts;
  StepFlags f;
  if (drifts < 2) return f;
  const std::uint64_t lagged = drifts - 2;
  const DriftReport r = drift_report(lagged);
  f.run_failed =
      r.bead_failed || r.max_overlap > config.numerics.max_overlap_over_d * c.diameter_cm;
  const double listed = static_cast<std::int64_t>(lagged) > list_drift
                            ? std::sqrt(r.max_displacement2)
                            : 0.0;  // those positions were the list's
  const double reach = listed + dt * (std::sqrt(r.max_speed2) + dt * max_acceleration_cm_s2);
  f.list_outdated = reach > 0.5 * skin_cm;
  return f;
}

void Simulation::Impl::body(int tid, std::int64_t steps) {
  const std::int64_t first_step = step;
  if (tid == 0) steps_done = 0;
  // Each sweep over the beads but the last finishes one step and starts the next.
  integrate_first(tid, first_step);
  team.barrier();  // every bead has moved before a thread's pairs read it
  for (std::int64_t s = 0; s < steps; ++s) {
    const StepFlags flags = lagged_flags(tid);
    if (flags.run_failed) return;
    if ((rebuild_needed || flags.list_outdated) && !rebuild(tid)) return;
    const bool last = s + 1 == steps;
    sweep(tid, last ? std::optional<std::int64_t>{} : first_step + s + 1);
    if (tid == 0) steps_done = s + 1;
  }
}

// --- the neighbour list ----------------------------------------------------------------------

bool Simulation::Impl::rebuild(int tid) {
  team.barrier();  // every sweep is done, and everyone has read rebuild_needed
  // A bead that left the domain or is not finite in the last drift has no cell: the run stops.
  for (const ThreadScratch& ts : scratch) {
    if (ts.bad_index != kNone) return false;
  }
  const std::size_t n_old = n;
  if (tid == 0) {
    rebuild_sort();
    keep_last_list();
  }
  rebuild_permute(tid);  // starts at a barrier
  if (tid == 0) {
    n = order.size();
    balance_ranges(n_old);
    counts.resize(n);
  }
  team.barrier();
  take_pending(tid);
  rebuild_count(tid);
  team.barrier();
  if (tid == 0) {
    pair_offset.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) pair_offset[i + 1] = pair_offset[i] + counts[i];
    const std::size_t np = pair_offset[n];
    pairs.resize(np);
  }
  team.barrier();
  rebuild_fill(tid);
  team.barrier();
  lay_out_pair_loads(tid);
  if (tid == 0) {
    rebuild_needed = false;
    walls_changed = false;
    list_drift = static_cast<std::int64_t>(scratch[0].drifts) - 1;
    ++rebuilds;
  }
  team.barrier();
  return true;
}

// This thread's crossings to complete, from every thread's as a rebuild gathered and renumbered
// them, in bead order.
void Simulation::Impl::take_pending(int tid) {
  ThreadScratch& ts = scratch[static_cast<std::size_t>(tid)];
  const std::size_t b = begin(tid), e = end(tid);
  ts.pending.clear();
  for (const PendingCrossing& pc : pending) {
    if (pc.index >= b && pc.index < e) ts.pending.push_back(pc);
  }
  std::sort(ts.pending.begin(), ts.pending.end(),
            [](const PendingCrossing& p, const PendingCrossing& q) { return p.index < q.index; });
}

void Simulation::Impl::rebuild_sort() {
  const std::size_t n_old = n;
  // Beads below the removal depth leave, or are put back on top of the packing at rest.
  std::vector<std::uint32_t> fallen;
  for (std::size_t i = 0; i < n_old; ++i) {
    if (motion[i].z < removal_z) fallen.push_back(static_cast<std::uint32_t>(i));
  }
  old_to_new.assign(n_old, kNone);
  std::vector<std::uint8_t> gone(n_old, 0);
  for (const std::uint32_t i : fallen) {
    if (config.numerics.reinject) {
      reinject_bead(i);
    } else {
      gone[i] = 1;
      ++removed;
    }
  }

  // Counting sort by cell of a 2-D grid in x–z whose cells are one cutoff wide.
  double zmin = INFINITY, zmax = -INFINITY;
  for (std::size_t i = 0; i < n_old; ++i) {
    if (gone[i]) continue;
    zmin = std::min(zmin, motion[i].z);
    zmax = std::max(zmax, motion[i].z);
  }
  if (!std::isfinite(zmin)) zmin = zmax = 0.0;
  const double cell = c.diameter_cm + skin_cm;
  grid_x0 = -x_limit - cell;
  grid_z0 = zmin - cell;
  grid_inv = 1.0 / cell;
  grid_nx = static_cast<int>((2.0 * (x_limit + cell)) * grid_inv) + 1;
  grid_nz = static_cast<int>((zmax - grid_z0 + cell) * grid_inv) + 1;
  const std::size_t ncell = static_cast<std::size_t>(grid_nx) * static_cast<std::size_t>(grid_nz);
  cell_start.assign(ncell + 1, 0);
  cell_of.assign(n_old, 0);
  for (std::size_t i = 0; i < n_old; ++i) {
    if (gone[i]) continue;
    const int cx = std::clamp(static_cast<int>((motion[i].x - grid_x0) * grid_inv), 0, grid_nx - 1);
    const int cz = std::clamp(static_cast<int>((motion[i].z - grid_z0) * grid_inv), 0, grid_nz - 1);
    cell_of[i] = static_cast<std::uint32_t>(cz * grid_nx + cx);
    ++cell_start[cell_of[i] + 1];
  }
  for (std::size_t k = 0; k < ncell; ++k) cell_start[k + 1] += cell_start[k];
  const std::size_t n_new = cell_start[ncell];
  order.assign(n_new, 0);
  std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n_old; ++i) {
    if (gone[i]) continue;
    const std::uint32_t k = fill[cell_of[i]]++;
    order[k] = static_cast<std::uint32_t>(i);
    old_to_new[i] = k;
  }
  pending.clear();
  for (const ThreadScratch& ts : scratch)
    pending.insert(pending.end(), ts.pending.begin(), ts.pending.end());
  for (PendingCrossing& pc : pending) pc.index = old_to_new[pc.index];
}

// A fallen bead comes back at rest, as a new bead, at a random x on the insertion line (one bead
// above the packing as it was at the opening) where it overlaps nobody; higher if that row is full.
void Simulation::Impl::reinject_bead(std::uint32_t i) {
  const double d = c.diameter_cm;
  const double half_room = 0.5 * config.silo.width_cm - 0.55 * d;
  const double clear2 = (1.05 * d) * (1.05 * d);
  double zi = insertion_z, xi = 0.0;
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0 && attempt % 64 == 0) zi += 1.05 * d;
    xi = rng.uniform(-half_room, half_room);
    bool free = true;
    for (std::size_t j = 0; j < n && free; ++j) {
      const double dx = motion[j].x - xi, dz = motion[j].z - zi;
      free = j == i || dx * dx + dz * dz >= clear2;
    }
    if (free) break;
  }
  ++reinjected;
  id[i] = next_id++;
  crossed[i] = 0;
  vx[i] = vy[i] = vz[i] = wx[i] = wy[i] = wz[i] = 0.0;
  motion[i] = {xi, 0.5 * gap_cm, zi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  plate_sx[i] = plate_sy[i] = plate_sz[i] = 0.0;
  std::fill_n(&wall_seg[i * kWallSlots], kWallSlots, std::int8_t{-1});
  std::fill_n(&wall_xi[i * kWallSlots * 3], kWallSlots * 3, 0.0);
}

void Simulation::Impl::keep_last_list() {
  std::swap(last_pair_offset, pair_offset);
  std::swap(last_partner, pairs.partner);
  std::swap(last_spring, pairs.spring);
}

// The spring that new beads i < j had in the old list, from its owner's side there (the lower old
// index), turned to i's: zero where they were not a pair or their spring was zero. Each thread
// looks up its own beads' pairs, where a serial pass once sorted the old springs by new owner
// (some 1 % of a flowing paper bed's step, bench/RESULTS.md).
std::array<double, 3> Simulation::Impl::last_spring_of(std::uint32_t i, std::uint32_t j) const {
  const std::uint32_t a = order[i], b = order[j];
  const std::uint32_t owner = std::min(a, b), partner = std::max(a, b);
  for (std::uint32_t p = last_pair_offset[owner]; p < last_pair_offset[owner + 1]; ++p) {
    if (last_partner[p] != partner) continue;
    const double xi[3] = {last_spring[0][p], last_spring[1][p], last_spring[2][p]};
    if (xi[0] == 0.0 && xi[1] == 0.0 && xi[2] == 0.0) break;
    const double sign = a < b ? 1.0 : -1.0;
    return {sign * xi[0], sign * xi[1], sign * xi[2]};
  }
  return {0.0, 0.0, 0.0};
}

// The bead arrays into the new order, each thread a share of the new places; an array's buffers
// swap once every thread has done its share (perf put the permutation, done by one thread while
// the others waited, at some 2 % of a flowing paper bed's step on two threads).
void Simulation::Impl::rebuild_permute(int tid) {
  team.barrier([&] {  // the sort is done; the spares sized for it
    const std::size_t beads = order.size();
    tmp_d1.resize(beads), tmp_motion.resize(beads), tmp_i64.resize(beads), tmp_u8.resize(beads);
    tmp_i8.resize(beads * kWallSlots), tmp_d9.resize(beads * kWallSlots * 3);
  });
  const std::size_t n_new = order.size();
  const std::size_t from = ThreadTeam::begin(n_new, tid, team.size()),
                    to = ThreadTeam::begin(n_new, tid + 1, team.size());
  // One barrier an array: the spare that the swap hands back is resized with it, for the next
  // array of its stride (a spare only ever shrinks here, as a rebuild never adds beads).
  auto permute = [&](auto& v, std::size_t stride, auto& tmp) {
    for (std::size_t k = from; k < to; ++k) {
      const std::size_t old = order[k];
      for (std::size_t s = 0; s < stride; ++s) tmp[k * stride + s] = v[old * stride + s];
    }
    team.barrier([&] {
      v.swap(tmp);
      tmp.resize(n_new * stride);
    });
  };
  for (auto* f : per_bead_doubles()) permute(*f, 1, tmp_d1);
  permute(motion, 1, tmp_motion);
  permute(id, 1, tmp_i64);
  permute(crossed, 1, tmp_u8);
  permute(wall_seg, kWallSlots, tmp_i8);
  permute(wall_xi, kWallSlots * 3, tmp_d9);
}

// Calls visit(j) for every later bead j within the cutoff of bead i: the own cell (later beads
// only) and the four cells after it in sort order, so each pair is seen once.
template <typename Visit>
void Simulation::Impl::for_each_half_neighbour(std::size_t i, Visit visit) const {
  const double xi = motion[i].x, zi = motion[i].z;
  const int cx = std::clamp(static_cast<int>((xi - grid_x0) * grid_inv), 0, grid_nx - 1);
  const int cz = std::clamp(static_cast<int>((zi - grid_z0) * grid_inv), 0, grid_nz - 1);
  const int dcx[5] = {0, 1, -1, 0, 1}, dcz[5] = {0, 0, 1, 1, 1};
  for (int k = 0; k < 5; ++k) {
    const int ax = cx + dcx[k], az = cz + dcz[k];
    if (ax < 0 || ax >= grid_nx || az >= grid_nz) continue;
    const std::size_t cell = static_cast<std::size_t>(az) * static_cast<std::size_t>(grid_nx) +
                             static_cast<std::size_t>(ax);
    const std::uint32_t first = k == 0 ? static_cast<std::uint32_t>(i + 1) : 0u;
    for (std::uint32_t j = std::max(cell_start[cell], first); j < cell_start[cell + 1]; ++j) {
      const double dx = xi - motion[j].x, dz = zi - motion[j].z;
      if (dx * dx + dz * dz < cutoff2) visit(j);
    }
  }
}

void Simulation::Impl::rebuild_count(int tid) {
  const std::size_t e = end(tid);
  for (std::size_t i = begin(tid); i < e; ++i) {
    std::uint32_t count = 0;
    for_each_half_neighbour(i, [&](std::uint32_t) { ++count; });
    counts[i] = count;
  }
}

void Simulation::Impl::rebuild_fill(int tid) {
  const std::size_t e = end(tid);
  for (std::size_t i = begin(tid); i < e; ++i) {
    std::uint32_t p = pair_offset[i];
    for_each_half_neighbour(i, [&](std::uint32_t j) {
      pairs.owner[p] = static_cast<std::uint32_t>(i);
      pairs.partner[p] = j;
      const std::array<double, 3> xi = last_spring_of(static_cast<std::uint32_t>(i), j);
      for (std::size_t a = 0; a < 3; ++a) pairs.spring[a][p] = xi[a];
      ++p;
    });
    wall_candidates(i, !walls_changed);
    x0[i] = motion[i].x;
    z0[i] = motion[i].z;
  }
}

void Simulation::Impl::wall_candidates(std::size_t i, bool keep_history) {
  std::int8_t old_seg[kWallSlots];
  double old_xi[kWallSlots * 3];
  std::copy_n(&wall_seg[i * kWallSlots], kWallSlots, old_seg);
  std::copy_n(&wall_xi[i * kWallSlots * 3], kWallSlots * 3, old_xi);
  const double reach = c.radius_cm + skin_cm;
  int slot = 0;
  for (std::size_t s = 0; s < walls.size(); ++s) {
    const WallSegment& w = walls[s];
    const double ex = w.bx_cm - w.ax_cm, ez = w.bz_cm - w.az_cm;
    const double bx = motion[i].x, bz = motion[i].z;
    double t = ((bx - w.ax_cm) * ex + (bz - w.az_cm) * ez) / (ex * ex + ez * ez);
    t = std::clamp(t, 0.0, 1.0);
    const double dx = bx - (w.ax_cm + t * ex), dz = bz - (w.az_cm + t * ez);
    if (dx * dx + dz * dz >= reach * reach) continue;
    if (slot == kWallSlots) {
      // Never throw inside the team (the others would wait at the next barrier): flag it.
      wall_overflow.store(true, std::memory_order_relaxed);
      break;
    }
    double* xi = &wall_xi[(i * kWallSlots + static_cast<std::size_t>(slot)) * 3];
    xi[0] = xi[1] = xi[2] = 0.0;
    for (int k = 0; keep_history && k < kWallSlots; ++k) {
      if (old_seg[k] == static_cast<std::int8_t>(s)) std::copy_n(&old_xi[k * 3], 3, xi);
    }
    wall_seg[i * kWallSlots + static_cast<std::size_t>(slot)] = static_cast<std::int8_t>(s);
    ++slot;
  }
  for (int k = slot; k < kWallSlots; ++k) {
    wall_seg[i * kWallSlots + static_cast<std::size_t>(k)] = -1;
    std::fill_n(&wall_xi[(i * kWallSlots + static_cast<std::size_t>(k)) * 3], 3, 0.0);
  }
}

// --- the public face -------------------------------------------------------------------------

Simulation::Simulation(const SimulationConfig& config, const std::vector<BeadState>& beads,
                       int threads)
    : impl_(std::make_unique<Impl>(config, threads)) {
  const auto errors = validate(config);
  if (!errors.empty()) throw std::invalid_argument(errors.front().message());
  // A bead lists at most some eight neighbours within the skin in one layer, four pairs a bead: a
  // bound with room that keeps every load slot within the incidence table's reach.
  constexpr std::size_t kMaxBeads = IncidenceTable::kMaxSlots / 8;
  if (beads.size() > kMaxBeads) {
    throw std::invalid_argument("beads: at most " + std::to_string(kMaxBeads) + " beads, not " +
                                std::to_string(beads.size()));
  }
  kernel_isa();  // decided here, once, not in the team's threads
  impl_->setup(beads);
}

Simulation::~Simulation() = default;

void Simulation::set_orifice_open(bool open) {
  if (open == impl_->open) return;
  impl_->open = open;
  if (open) {
    // Reinjected beads keep the fill at the height it had when the flow began.
    double top = 0.0;
    for (std::size_t i = 0; i < impl_->n; ++i) top = std::max(top, impl_->motion[i].z);
    impl_->insertion_z = top + impl_->c.diameter_cm;
  }
  impl_->walls = build_walls(impl_->config.silo, open, impl_->walls_top);
  impl_->walls_changed = true;
  impl_->rebuild_needed = true;
}

bool Simulation::orifice_open() const {
  return impl_->open;
}

void Simulation::advance(std::int64_t steps) {
  Impl& s = *impl_;
  if (steps <= 0) return;
  for (auto& ts : s.scratch) {
    ts.finished.clear();
    ts.max_overlap = 0.0;
    ts.bad_index = kNone;
  }
  s.team.run([&](int tid) { s.body(tid, steps); });
  s.step += s.steps_done;
  s.time = static_cast<double>(s.step) * s.dt;
  s.last_max_overlap = 0.0;
  std::vector<FinishedCrossing> done;
  for (auto& ts : s.scratch) {
    s.last_max_overlap = std::max(s.last_max_overlap, ts.max_overlap);
    done.insert(done.end(), ts.finished.begin(), ts.finished.end());
  }
  std::sort(done.begin(), done.end(), [](const FinishedCrossing& a, const FinishedCrossing& b) {
    return a.step != b.step ? a.step < b.step : a.sequence < b.sequence;
  });
  for (const auto& f : done) s.crossings.push_back(f.crossing);
  if (s.wall_overflow.load()) {
    throw SimulationError("a bead is near more than three walls at once; the silo is too small");
  }
  const double bound = s.config.numerics.max_overlap_over_d * s.c.diameter_cm;
  if (s.last_max_overlap > bound) {
    std::ostringstream m;
    m << "numerical failure at t = " << s.time << " s (step " << s.step << "): an overlap of "
      << s.last_max_overlap / s.c.diameter_cm << " d exceeds the bound of "
      << s.config.numerics.max_overlap_over_d << " d; try a smaller time step";
    throw SimulationError(m.str());
  }
  // After the overlap: in a sweep the pairs come before the drift.
  for (const auto& ts : s.scratch) {
    if (ts.bad_index != kNone) s.fail_bad_bead(ts.bad_index);
  }
}

std::int64_t Simulation::step_count() const {
  return impl_->step;
}
double Simulation::time_s() const {
  return impl_->time;
}
double Simulation::time_step_s() const {
  return impl_->dt;
}
std::size_t Simulation::bead_count() const {
  return impl_->n;
}
int Simulation::threads() const {
  return impl_->team.size();
}

std::vector<ExitCrossing> Simulation::take_crossings() {
  std::vector<ExitCrossing> out;
  out.swap(impl_->crossings);
  std::stable_sort(out.begin(), out.end(), [](const ExitCrossing& a, const ExitCrossing& b) {
    return a.time_s < b.time_s;
  });
  return out;
}

double Simulation::kinetic_energy_erg() const {
  const Impl& s = *impl_;
  double e = 0.0;
  for (std::size_t i = 0; i < s.n; ++i) {
    e += 0.5 * s.c.mass_g * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]);
    e += 0.5 * s.c.inertia_g_cm2 * (s.wx[i] * s.wx[i] + s.wy[i] * s.wy[i] + s.wz[i] * s.wz[i]);
  }
  return e;
}

double Simulation::max_bead_speed_cm_s() const {
  const Impl& s = *impl_;
  double v2 = 0.0;
  for (std::size_t i = 0; i < s.n; ++i) {
    v2 = std::max(v2, s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]);
  }
  return std::sqrt(v2);
}

double Simulation::max_overlap_over_d() const {
  return impl_->last_max_overlap / impl_->c.diameter_cm;
}
std::int64_t Simulation::neighbour_rebuilds() const {
  return impl_->rebuilds;
}
std::size_t Simulation::neighbour_pairs() const {
  return impl_->pairs.size();
}
std::int64_t Simulation::beads_removed() const {
  return impl_->removed;
}
std::int64_t Simulation::beads_reinjected() const {
  return impl_->reinjected;
}

std::array<double, 3> Simulation::wall_force_dyn(WallKind kind) const {
  Vec3 sum{};
  for (const auto& ts : impl_->scratch) sum = sum + ts.wall_force[static_cast<std::size_t>(kind)];
  return {sum.x, sum.y, sum.z};
}

std::array<double, 3> Simulation::plate_force_dyn() const {
  Vec3 sum{};
  for (const auto& ts : impl_->scratch) sum = sum + ts.wall_force[kWallKindCount];
  return {sum.x, sum.y, sum.z};
}

std::vector<BeadState> Simulation::beads() const {
  const Impl& s = *impl_;
  std::vector<BeadState> out(s.n);
  for (std::size_t i = 0; i < s.n; ++i) {
    const MotionState& m = s.motion[i];
    out[i] = {s.id[i], m.x, m.y, m.z, s.vx[i], s.vy[i], s.vz[i], s.wx[i], s.wy[i], s.wz[i]};
  }
  std::sort(out.begin(), out.end(),
            [](const BeadState& a, const BeadState& b) { return a.id < b.id; });
  return out;
}

std::vector<std::array<double, 2>> Simulation::centres_near_exit(double half_height_cm) const {
  const Impl& s = *impl_;
  std::vector<std::array<double, 2>> out;
  for (std::size_t i = 0; i < s.n; ++i) {
    if (std::fabs(s.motion[i].z) < half_height_cm) out.push_back({s.motion[i].x, s.motion[i].z});
  }
  return out;
}

const ContactConstants& Simulation::constants() const {
  return impl_->c;
}
const SimulationConfig& Simulation::config() const {
  return impl_->config;
}
const std::vector<WallSegment>& Simulation::walls() const {
  return impl_->walls;
}

std::size_t Simulation::memory_bytes() const {
  const Impl& s = *impl_;
  std::size_t bytes = 0;
  auto add = [&](const auto& v) { bytes += v.capacity() * sizeof(v[0]); };
  for (auto* f : const_cast<Impl&>(s).per_bead_doubles()) add(*f);
  add(s.id), add(s.crossed), add(s.wall_seg), add(s.wall_xi);
  add(s.pair_offset), add(s.pair_slot), add(s.near_wall), add(s.wall_load);
  bytes += s.pairs.bytes() + s.incidences.bytes();
  add(s.motion);
  add(s.order), add(s.old_to_new), add(s.cell_of), add(s.cell_start), add(s.counts);
  add(s.last_pair_offset), add(s.last_partner);
  for (const auto& a : s.last_spring) add(a);
  add(s.tmp_d1), add(s.tmp_d9);
  for (const auto& ts : s.scratch) add(ts.near_wall), add(ts.partnered);
  return bytes;
}

}  // namespace siloflow::dem
