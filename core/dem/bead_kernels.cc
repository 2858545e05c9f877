// The bead kernels (force_kernels.h): the first half-kick and the drift; the plate contacts and the
// second half-kick; and the two fused, bead by bead, kLanes beads at a time. Compiled once per
// instruction set (kernel_isa.h).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <type_traits>

#include "core/dem/contact_law.h"
#include "core/dem/force_kernels.h"
#include "core/dem/kernel_isa.h"
#include "core/dem/motion_lanes.h"
#include "core/dem/simd.h"

namespace siloflow::dem {

using simd::kLanes;
using simd::Lanes;

namespace {

// Beads go kLanes at a time, one block, not several in lockstep as the pairs do: two blocks won
// 2.5 % with AVX-512's 32 vector registers (44.1 → 43.0 ns per particle-step on the standard bed)
// and cost half as much again with AVX2's 16, where they spill (214 ns against 139 on Zen 1;
// bench/RESULTS.md). kick_and_drift takes two blocks a turn, but only their plate contacts side by
// side, each block's kick and drift after, which spills nothing that shows on either.

// One bead (T = double) or kLanes consecutive beads (T = Lanes), with the same operations each
// way. The blocks are always inlined: each instruction set's object of the kernels must get its
// own copy, not share one (kernel_isa.h).
template <typename T>
constexpr int width_of() {
  return std::is_same_v<T, double> ? 1 : kLanes;
}
template <typename T>
[[gnu::always_inline]] inline T load_at(const double* p) {
  if constexpr (std::is_same_v<T, double>) {
    return *p;
  } else {
    return simd::load(p);
  }
}
[[gnu::always_inline]] inline void store_at(double* p, double v) {
  *p = v;
}
template <typename T>
[[gnu::always_inline]] inline void store_at(double* p, T v) {
  simd::store(p, v);
}
[[gnu::always_inline]] inline double lane(double v, int) {
  return v;
}
[[gnu::always_inline]] inline double lane(Lanes v, int k) {
  return v[k];
}
[[gnu::always_inline]] inline bool lane(bool m, int) {
  return m;
}
[[gnu::always_inline]] inline bool lane(simd::Mask m, int k) {
  return m[k] != 0;
}
[[gnu::always_inline]] inline bool any(bool m) {
  return m;
}
[[gnu::always_inline]] inline bool any(simd::Mask m) {
  for (int k = 0; k < kLanes; ++k) {
    if (m[k]) return true;
  }
  return false;
}
[[gnu::always_inline]] inline double abs_of(double v) {
  return std::fabs(v);
}
[[gnu::always_inline]] inline Lanes abs_of(Lanes v) {
  return select(v < 0.0, -v, v);
}
[[gnu::always_inline]] inline simd::Mask or_masks(simd::Mask a, simd::Mask b) {
  return a | b;
}
[[gnu::always_inline]] inline bool or_masks(bool a, bool b) {
  return a || b;
}
[[gnu::always_inline]] inline simd::Mask and_masks(simd::Mask a, simd::Mask b) {
  return a & b;
}
[[gnu::always_inline]] inline bool and_masks(bool a, bool b) {
  return a && b;
}
[[gnu::always_inline]] inline simd::Mask not_mask(simd::Mask a) {
  return ~a;
}
[[gnu::always_inline]] inline bool not_mask(bool a) {
  return !a;
}

// The motion records the contact loops read: four records as two four-wide rows each (the
// transpose of the lanes) and the last field.
[[gnu::always_inline]] inline void store_motion(MotionState* m, const Vec3& r, const Vec3& v,
                                                const Vec3& w) {
  *m = {r.x, r.y, r.z, v.x, v.y, v.z, w.x, w.y, w.z};
}
[[gnu::always_inline]] inline void store_motion(MotionState* m, const Vec3T<Lanes>& r,
                                                const Vec3T<Lanes>& v, const Vec3T<Lanes>& w) {
  const Lanes low[kLanes] = {r.x, r.y, r.z, v.x}, high[kLanes] = {v.y, v.z, w.x, w.y};
  Lanes rows_low[kLanes], rows_high[kLanes];
  simd::transpose(low, rows_low);
  simd::transpose(high, rows_high);
  for (int k = 0; k < kLanes; ++k) {
    auto* bytes = reinterpret_cast<unsigned char*>(m + k);  // the record's 9 doubles, in order
    std::memcpy(bytes, &rows_low[k], sizeof(Lanes));
    std::memcpy(bytes + offsetof(MotionState, vy), &rows_high[k], sizeof(Lanes));
    m[k].wz = w.z[k];
  }
}
template <typename T>
struct DriftAccumulator {
  T max_displacement2{}, max_speed2{}, max_overlap{};
  Vec3T<T> plate_load{};
};

// The bead's force f and torque t and its velocities v, w after the second half-kick: from the
// arrays where a call to advance starts, or straight from the kick when the two are fused
// (kick_and_drift).
template <typename T>
struct StepLoad {
  Vec3T<T> f, t, v, w;
};

template <typename T>
[[gnu::always_inline]] inline Vec3T<T> load3_at(const double* x, const double* y, const double* z,
                                                std::size_t i) {
  return {load_at<T>(x + i), load_at<T>(y + i), load_at<T>(z + i)};
}

template <typename T>
[[gnu::always_inline]] inline StepLoad<T> load_step(const BeadArrays& a, std::size_t i) {
  return {load3_at<T>(a.fx, a.fy, a.fz, i), load3_at<T>(a.tx, a.ty, a.tz, i),
          load3_at<T>(a.vx, a.vy, a.vz, i), load3_at<T>(a.wx, a.wy, a.wz, i)};
}

// The motion record of bead i (T = double) or of kLanes beads from i.
template <typename T>
[[gnu::always_inline]] inline MotionT<T> load_motion(const MotionState* m, std::size_t i) {
  if constexpr (std::is_same_v<T, double>) {
    const MotionState& s = m[i];
    return {{s.x, s.y, s.z}, {s.vx, s.vy, s.vz}, {s.wx, s.wy, s.wz}};
  } else {
    return motion_lanes(m[i], m[i + 1], m[i + 2], m[i + 3]);
  }
}

// The first half-kick and the drift from the position r_now, and the motion record written.
template <typename T>
[[gnu::always_inline]] inline void drift_block(double dt, const Domain& dom, const BeadArrays& a,
                                               std::size_t i, const Vec3T<T>& r_now,
                                               const StepLoad<T>& last, DriftAccumulator<T>& acc,
                                               std::vector<CrossingCandidate>& crossings,
                                               std::optional<std::size_t>& first_outside) {
  constexpr int lanes = width_of<T>();
  const double hk = dom.kick_per_force, hr = dom.kick_per_torque;
  const Vec3T<T> f = last.f, t = last.t;
  const Vec3T<T> v = last.v + hk * f, w = last.w + hr * t;
  const Vec3T<T> r{r_now.x + dt * v.x, r_now.y + dt * v.y, r_now.z + dt * v.z};
  store_at(a.vx + i, v.x), store_at(a.vy + i, v.y), store_at(a.vz + i, v.z);
  store_at(a.wx + i, w.x), store_at(a.wy + i, w.y), store_at(a.wz + i, w.z);
  // Predicted velocities at t + dt, from the last force, for the velocity-dependent forces.
  const Vec3T<T> pv = v + hk * f, pw = w + hr * t;
  store_motion(a.motion + i, r, pv, pw);
  const T dx = r.x - load_at<T>(a.x0 + i), dz = r.z - load_at<T>(a.z0 + i);
  acc.max_displacement2 = max_of(acc.max_displacement2, dx * dx + dz * dz);
  acc.max_speed2 = max_of(acc.max_speed2, v.x * v.x + v.z * v.z);
  // Written so that NaN fails it.
  const auto inside = and_masks(and_masks(abs_of(r.x) <= dom.x_limit_cm, r.y >= 0.0),
                                and_masks(r.y <= dom.gap_cm, r.z <= dom.top_cm));
  if (!first_outside && any(not_mask(inside))) {
    for (int k = 0; k < lanes && !first_outside; ++k) {
      if (!lane(inside, k)) first_outside = i + static_cast<std::size_t>(k);
    }
  }
  // Exit-line crossings: rare, so looked at one by one. The start of the step is recovered
  // exactly enough from the drift (z − dt·v) and the kick (v − dt/2·a).
  if (any(r.z <= 0.0)) {
    for (int k = 0; k < lanes; ++k) {
      const std::size_t b = i + static_cast<std::size_t>(k);
      const double z_old = lane(r.z, k) - dt * lane(v.z, k);
      if (lane(r.z, k) > 0.0 || a.crossed[b] || z_old <= 0.0) continue;
      append_crossing(crossings,
                      {static_cast<std::uint32_t>(b), lane(r.x, k) - dt * lane(v.x, k), z_old,
                       lane(v.x, k) - hk * lane(f.x, k), lane(v.z, k) - hk * lane(f.z, k)});
    }
  }
}

// A bead's own contacts at t + dt: with the plates, and with the walls where it is near one.
template <typename T>
struct OwnLoad {
  Vec3T<T> f, t;
};

// The plate contact at the motion record's position and velocities (a bead touches at most one
// plate, the gap being wider than a bead); its spring stored, its load and overlap accumulated.
// Computed in the kick, from the record the drift wrote, rather than right after the drift: its
// force and torque then never go to memory and back.
template <typename T>
[[gnu::always_inline]] inline OwnLoad<T> plate_block(const ContactConstants& c, double dt,
                                                     const Domain& dom, const BeadArrays& a,
                                                     std::size_t i, const MotionT<T>& m,
                                                     DriftAccumulator<T>& acc) {
  const double rad = c.radius_cm;
  const Vec3T<T>& r = m.r;
  const auto near_plate = r.y < rad;  // y = 0; else perhaps y = gap
  const auto touch = or_masks(near_plate, r.y > dom.gap_cm - rad);
  const T zero{}, one = zero + 1.0;
  const AlongY<T> n{select(near_plate, one, -one)};
  const T overlap = select(near_plate, rad - r.y, r.y - (dom.gap_cm - rad));
  const Vec3T<T> u = m.v - rad * cross(m.w, n);
  Vec3T<T> s{load_at<T>(a.plate_sx + i), load_at<T>(a.plate_sy + i), load_at<T>(a.plate_sz + i)};
  const ContactForceT<T> cf = contact_force(c, n, overlap, u, s, c.plate_friction, dt);
  const Vec3T<T> torque = rad * cross(cf.tangential, n);
  store_at(a.plate_sx + i, select(touch, s.x, zero));
  store_at(a.plate_sy + i, select(touch, s.y, zero));
  store_at(a.plate_sz + i, select(touch, s.z, zero));
  const Vec3T<T> force{select(touch, cf.force.x, zero), select(touch, cf.force.y, zero),
                       select(touch, cf.force.z, zero)};
  acc.plate_load = acc.plate_load - force;
  acc.max_overlap = max_of(acc.max_overlap, select(touch, overlap, zero));
  return {force,
          {select(touch, torque.x, zero), select(touch, torque.y, zero),
           select(touch, torque.z, zero)}};
}

[[gnu::always_inline]] inline void add_to_lane(double& v, int, double x) {
  v = v + x;
}
[[gnu::always_inline]] inline void add_to_lane(Lanes& v, int k, double x) {
  v[k] = v[k] + x;
}

// The walls' loads of the beads near one that fall in [i, i + lanes), added lane by lane to the
// plate's, segment by segment: the order they were always summed in.
template <typename T>
[[gnu::always_inline]] inline void add_walls(const KickExtras& in, std::size_t i, std::size_t& next,
                                             OwnLoad<T>& own) {
  constexpr std::size_t lanes = width_of<T>();
  for (; next < in.wall_count && in.wall_bead[next] < i + lanes; ++next) {
    const int k = static_cast<int>(in.wall_bead[next] - i);
    const WallLoad& w = in.wall_load[next];
    for (int s = 0; s < w.count; ++s) {
      add_to_lane(own.f.x, k, w.force[s][0]), add_to_lane(own.f.y, k, w.force[s][1]);
      add_to_lane(own.f.z, k, w.force[s][2]);
      add_to_lane(own.t.x, k, w.torque[s][0]), add_to_lane(own.t.y, k, w.torque[s][1]);
      add_to_lane(own.t.z, k, w.torque[s][2]);
    }
  }
}

// A drift pass's accumulators, into its outcome.
[[gnu::always_inline]] inline void reduce_into(DriftOutcome& out,
                                               const DriftAccumulator<double>& a) {
  out.max_displacement2 = std::max(out.max_displacement2, a.max_displacement2);
  out.max_speed2 = std::max(out.max_speed2, a.max_speed2);
  out.max_overlap = std::max(out.max_overlap, a.max_overlap);
  out.plate_load[0] += a.plate_load.x;
  out.plate_load[1] += a.plate_load.y;
  out.plate_load[2] += a.plate_load.z;
}
[[gnu::always_inline]] inline void reduce_into(DriftOutcome& out,
                                               const DriftAccumulator<Lanes>& a) {
  for (int k = 0; k < kLanes; ++k) {
    reduce_into(
        out, DriftAccumulator<double>{a.max_displacement2[k],
                                      a.max_speed2[k],
                                      a.max_overlap[k],
                                      {a.plate_load.x[k], a.plate_load.y[k], a.plate_load.z[k]}});
  }
}

// One bead's pair loads, summed in its incidence order: a whole PairLoad, the rows (force, 0) and
// (torque, 0) side by side, one register under AVX-512.
struct PairSum {
  simd::WideLanes load{};
  [[gnu::always_inline]] Lanes force() const { return simd::low_half(load); }
  [[gnu::always_inline]] Lanes torque() const { return simd::high_half(load); }
};

// One entry of the incidence table (force_kernels.h) added to its bead's sums. The partner's force
// is the owner's, negated, its torque the same: the entry broadcast to every 32-bit lane has
// kPartner in the top bit of each double, and masked to that bit in the force's lanes it flips
// their signs. No shift or scalar decode: five instructions an entry under AVX-512 where the entry
// as slot and low bit took nine (bench/RESULTS.md).
[[gnu::always_inline]] inline void add_incidence(PairSum& sum, const double* load,
                                                 std::uint32_t entry) {
  using Words = std::uint32_t __attribute__((vector_size(sizeof(simd::WideLanes))));
  constexpr std::int64_t kSign = std::numeric_limits<std::int64_t>::min();
  const simd::WideMask force_signs{kSign, kSign, kSign, kSign, 0, 0, 0, 0};
  const double* l = load + (entry & ~IncidenceTable::kPartner);
  const simd::WideMask sign = reinterpret_cast<simd::WideMask>(Words{} + entry) & force_signs;
  sum.load += reinterpret_cast<simd::WideLanes>(
      reinterpret_cast<simd::WideMask>(simd::load<simd::WideLanes>(l)) ^ sign);
}

// What the second half-kick needs besides the beads.
struct KickInput {
  const double* load;  // the pair loads (PairLoad), as doubles
  const std::uint32_t* entry;
  std::size_t width;
  double kick_per_force, kick_per_torque, weight;
};

// Four consecutive beads' pair sums side by side (four independent chains of additions, one
// register each under AVX-512), as lanes.
[[gnu::always_inline]] inline void pair_sums(const KickInput& in, std::size_t i, Vec3T<Lanes>& f,
                                             Vec3T<Lanes>& t) {
  PairSum sum[kLanes];
  for (std::size_t k = 0; k < in.width; ++k) {
    for (int b = 0; b < kLanes; ++b) {
      add_incidence(sum[b], in.load, in.entry[(i + static_cast<std::size_t>(b)) * in.width + k]);
    }
  }
  const Lanes fr[kLanes] = {sum[0].force(), sum[1].force(), sum[2].force(), sum[3].force()};
  const Lanes tr[kLanes] = {sum[0].torque(), sum[1].torque(), sum[2].torque(), sum[3].torque()};
  Lanes fc[kLanes], tc[kLanes];
  simd::transpose(fr, fc);
  simd::transpose(tr, tc);
  f = {fc[0], fc[1], fc[2]};
  t = {tc[0], tc[1], tc[2]};
}

// The second half-kick of one bead (T = double) or of kLanes consecutive beads (T = Lanes): the
// step's force (plate and walls, then the pairs in incidence order, then the weight) and torque,
// and the velocities at the end of the step. Nothing is stored.
template <typename T>
[[gnu::always_inline]] inline StepLoad<T> kick_block(const KickInput& in, const double* const* v,
                                                     const double* const* w, std::size_t i,
                                                     const OwnLoad<T>& own) {
  Vec3T<T> pf, pt;
  if constexpr (std::is_same_v<T, double>) {
    PairSum sum;
    for (std::size_t k = 0; k < in.width; ++k)
      add_incidence(sum, in.load, in.entry[i * in.width + k]);
    pf = {sum.load[0], sum.load[1], sum.load[2]};
    pt = {sum.load[4], sum.load[5], sum.load[6]};
  } else {
    pair_sums(in, i, pf, pt);
  }
  StepLoad<T> out;
  out.f = own.f + pf;
  out.f.z = out.f.z - in.weight;
  out.t = own.t + pt;
  out.v = load3_at<T>(v[0], v[1], v[2], i) + in.kick_per_force * out.f;
  out.w = load3_at<T>(w[0], w[1], w[2], i) + in.kick_per_torque * out.t;
  return out;
}

template <typename T>
[[gnu::always_inline]] inline void store_step(double* const* f, double* const* t, double* const* v,
                                              double* const* w, std::size_t i,
                                              const StepLoad<T>& s) {
  store_at(f[0] + i, s.f.x), store_at(f[1] + i, s.f.y), store_at(f[2] + i, s.f.z);
  store_at(t[0] + i, s.t.x), store_at(t[1] + i, s.t.y), store_at(t[2] + i, s.t.z);
  store_at(v[0] + i, s.v.x), store_at(v[1] + i, s.v.y), store_at(v[2] + i, s.v.z);
  store_at(w[0] + i, s.w.x), store_at(w[1] + i, s.w.y), store_at(w[2] + i, s.w.z);
}

// The end of the step of the watched beads that fall in [i, i + lanes); z: before the drift.
template <typename T>
[[gnu::always_inline]] inline void report_watched(const StepLoad<T>& s, const T& z, std::size_t i,
                                                  const Watch& watch, std::size_t& next) {
  constexpr std::size_t lanes = width_of<T>();
  for (; next < watch.count && watch.bead[next] < i + lanes; ++next) {
    const int k = static_cast<int>(watch.bead[next] - i);
    watch.out[next] = {lane(s.v.x, k), lane(s.v.z, k), lane(z, k)};
  }
}

// Where a sweep's kick is, bead by bead: the next wall load and watched bead to look at.
struct KickCursor {
  std::size_t wall = 0, watched = 0;
};

// The rest of a block's kick once its plate contact is known: its walls, its pairs' loads and the
// kick.
template <typename T>
[[gnu::always_inline]] inline StepLoad<T> kick_with(const KickInput& in, const KickExtras& extras,
                                                    const Watch& watch, const BeadArrays& a,
                                                    std::size_t i, const MotionT<T>& m,
                                                    OwnLoad<T> own, KickCursor& at) {
  const double* const v[3] = {a.vx, a.vy, a.vz};
  const double* const w[3] = {a.wx, a.wy, a.wz};
  add_walls(extras, i, at.wall, own);
  const StepLoad<T> end = kick_block<T>(in, v, w, i, own);
  report_watched(end, m.r.z, i, watch, at.watched);
  return end;
}

// One block of a kick: the motion record, the bead's own contacts, the pairs' loads and the kick.
template <typename T>
[[gnu::always_inline]] inline StepLoad<T> kick_at(const ContactConstants& c, double dt,
                                                  const Domain& dom, const BeadArrays& a,
                                                  const KickInput& in, const KickExtras& extras,
                                                  const Watch& watch, std::size_t i,
                                                  const MotionT<T>& m, DriftAccumulator<T>& acc,
                                                  KickCursor& at) {
  return kick_with(in, extras, watch, a, i, m, plate_block(c, dt, dom, a, i, m, acc), at);
}

// How far ahead kick_and_drift asks for its streams: every eighth bead (every turn of its loop,
// wherever a thread's range starts), one cache line of each of its 11 arrays of doubles and the 9
// lines of eight motion records it reads and writes, 32 beads ahead. The paper bed's hot state
// streams from memory in a dozen arrays at once, more than the hardware's prefetchers follow.
// Measured with the 20 arrays the kernel streamed before the plate contact moved into the kick
// (1.2 × 10⁵ beads, one thread, `--scale=0.3`, six pairs run in turn on the Zen 5 machine):
// 52.5–68.6 ns per particle-step without, 46.8–55.0 with (every pair faster; 8, 16, 24, 48, 64, 96
// and 128 beads ahead gave less, or a slowdown at 128).
constexpr std::size_t kPrefetchAhead = 32;

[[gnu::always_inline]] inline void prefetch_streams(const BeadArrays& b, std::size_t j) {
  for (const double* p : std::initializer_list<const double*>{
           b.vx, b.vy, b.vz, b.wx, b.wy, b.wz, b.plate_sx, b.plate_sy, b.plate_sz, b.x0, b.z0}) {
    __builtin_prefetch(p + j);
  }
  const char* motion = reinterpret_cast<const char*>(b.motion + j);
  for (std::size_t line = 0; line < 8 * sizeof(MotionState); line += 64) {
    __builtin_prefetch(motion + line, 1);
  }
}

KickInput kick_input(const Domain& domain, const PairArrays& pairs,
                     const IncidenceTable& incidences, const KickExtras& extras) {
  return {reinterpret_cast<const double*>(pairs.load.data()),
          incidences.entry.data(),
          incidences.width,
          domain.kick_per_force,
          domain.kick_per_torque,
          extras.weight_dyn};
}

}  // namespace

template <>
DriftOutcome drift<KernelIsa::SILOFLOW_KERNEL_ISA>(double dt, const Domain& domain,
                                                   const BeadArrays& beads, std::size_t first,
                                                   std::size_t last,
                                                   std::vector<CrossingCandidate>& crossings) {
  DriftAccumulator<Lanes> lanes;
  DriftAccumulator<double> tail;
  std::optional<std::size_t> first_outside;
  std::size_t i = first;
  for (; i + kLanes <= last; i += kLanes) {
    drift_block(dt, domain, beads, i, load_motion<Lanes>(beads.motion, i).r,
                load_step<Lanes>(beads, i), lanes, crossings, first_outside);
  }
  for (; i < last; ++i) {
    drift_block(dt, domain, beads, i, load_motion<double>(beads.motion, i).r,
                load_step<double>(beads, i), tail, crossings, first_outside);
  }
  DriftOutcome out;
  reduce_into(out, lanes), reduce_into(out, tail);
  out.first_outside = first_outside;
  return out;
}

template <>
DriftOutcome second_half_kick<KernelIsa::SILOFLOW_KERNEL_ISA>(
    const ContactConstants& constants, double dt, const Domain& domain, const BeadArrays& a,
    const PairArrays& pairs, const IncidenceTable& incidences, const KickExtras& extras,
    std::size_t first, std::size_t last, const Watch& watch) {
  const ContactConstants c = constants;  // in registers (see pair_kernel.cc, pair_loop)
  const KickInput in = kick_input(domain, pairs, incidences, extras);
  double* const f[3] = {a.fx, a.fy, a.fz};
  double* const t[3] = {a.tx, a.ty, a.tz};
  double* const v[3] = {a.vx, a.vy, a.vz};
  double* const w[3] = {a.wx, a.wy, a.wz};
  DriftAccumulator<Lanes> lanes;
  DriftAccumulator<double> tail;
  KickCursor at;
  std::size_t i = first;
  for (; i + kLanes <= last; i += kLanes) {
    const MotionT<Lanes> m = load_motion<Lanes>(a.motion, i);
    store_step(f, t, v, w, i, kick_at(c, dt, domain, a, in, extras, watch, i, m, lanes, at));
  }
  for (; i < last; ++i) {
    const MotionT<double> m = load_motion<double>(a.motion, i);
    store_step(f, t, v, w, i, kick_at(c, dt, domain, a, in, extras, watch, i, m, tail, at));
  }
  DriftOutcome out;
  reduce_into(out, lanes), reduce_into(out, tail);
  return out;
}

template <>
DriftOutcome kick_and_drift<KernelIsa::SILOFLOW_KERNEL_ISA>(
    const ContactConstants& constants, double dt, const Domain& domain, const BeadArrays& beads,
    const PairArrays& pairs, const IncidenceTable& incidences, const KickExtras& extras,
    std::size_t first, std::size_t last, const Watch& watch,
    std::vector<CrossingCandidate>& crossings) {
  const ContactConstants c = constants;  // in registers (see pair_kernel.cc, pair_loop)
  const KickInput in = kick_input(domain, pairs, incidences, extras);
  DriftAccumulator<Lanes> lanes;
  DriftAccumulator<double> tail;
  std::optional<std::size_t> first_outside;
  KickCursor at;
  std::size_t i = first;
  // Two blocks a turn, both plate contacts first: each is a chain of dependent arithmetic ending in
  // a square root and a division, and two independent chains overlap where one left the core
  // waiting (bench/RESULTS.md, "Fewer shuffles"). The same operations in the same order for every
  // bead as one block a turn.
  for (; i + 2 * kLanes <= last; i += 2 * kLanes) {
    if (i + kPrefetchAhead < last) prefetch_streams(beads, i + kPrefetchAhead);
    const MotionT<Lanes> m[2] = {load_motion<Lanes>(beads.motion, i),
                                 load_motion<Lanes>(beads.motion, i + kLanes)};
    const OwnLoad<Lanes> own[2] = {plate_block(c, dt, domain, beads, i, m[0], lanes),
                                   plate_block(c, dt, domain, beads, i + kLanes, m[1], lanes)};
    for (std::size_t b = 0; b < 2; ++b) {
      const std::size_t j = i + b * kLanes;
      const StepLoad<Lanes> end = kick_with(in, extras, watch, beads, j, m[b], own[b], at);
      drift_block(dt, domain, beads, j, m[b].r, end, lanes, crossings, first_outside);
    }
  }
  for (; i + kLanes <= last; i += kLanes) {
    const MotionT<Lanes> m = load_motion<Lanes>(beads.motion, i);
    const StepLoad<Lanes> end = kick_at(c, dt, domain, beads, in, extras, watch, i, m, lanes, at);
    drift_block(dt, domain, beads, i, m.r, end, lanes, crossings, first_outside);
  }
  for (; i < last; ++i) {
    const MotionT<double> m = load_motion<double>(beads.motion, i);
    const StepLoad<double> end = kick_at(c, dt, domain, beads, in, extras, watch, i, m, tail, at);
    drift_block(dt, domain, beads, i, m.r, end, tail, crossings, first_outside);
  }
  DriftOutcome out;
  reduce_into(out, lanes), reduce_into(out, tail);
  out.first_outside = first_outside;
  return out;
}

}  // namespace siloflow::dem
