// The bead kernels (force_kernels.h): the first half-kick, the drift and the plate contacts; the
// second half-kick; and the two fused, bead by bead, kLanes beads at a time.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <initializer_list>
#include <type_traits>

#include "core/dem/contact_law.h"
#include "core/dem/force_kernels.h"
#include "core/dem/kernel_target.h"
#include "core/dem/simd.h"

namespace siloflow::dem {

using simd::kLanes;
using simd::Lanes;

namespace {

// Beads go kLanes at a time, one block, not several in lockstep as the pairs do: two blocks won
// 2.5 % with AVX-512's 32 vector registers (44.1 → 43.0 ns per particle-step on the standard bed)
// and cost half as much again with AVX2's 16, where they spill (214 ns against 139 on Zen 1;
// bench/RESULTS.md).

// One bead (T = double) or kLanes consecutive beads (T = Lanes), with the same operations each
// way. The blocks are always inlined: each instruction-set clone of a kernel must get its own
// copy, not share one compiled for the baseline.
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
  T max_displacement2{}, max_overlap{};
  Vec3T<T> plate_load{};
};

// The bead's force f and torque t of the last step and its velocities v, w at its end: from the
// arrays, or straight from the second half-kick when the two are fused (kick_and_drift).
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

template <typename T>
[[gnu::always_inline]] inline void drift_block(const ContactConstants& c, double dt,
                                               const Domain& dom, const BeadArrays& a,
                                               std::size_t i, const StepLoad<T>& last,
                                               DriftAccumulator<T>& acc,
                                               std::vector<CrossingCandidate>& crossings,
                                               std::optional<std::size_t>& first_outside) {
  constexpr int lanes = width_of<T>();
  const double hk = dom.kick_per_force, hr = dom.kick_per_torque, rad = c.radius_cm;
  const Vec3T<T> f = last.f, t = last.t;
  const Vec3T<T> v = last.v + hk * f, w = last.w + hr * t;
  const Vec3T<T> r{load_at<T>(a.x + i) + dt * v.x, load_at<T>(a.y + i) + dt * v.y,
                   load_at<T>(a.z + i) + dt * v.z};
  store_at(a.vx + i, v.x), store_at(a.vy + i, v.y), store_at(a.vz + i, v.z);
  store_at(a.wx + i, w.x), store_at(a.wy + i, w.y), store_at(a.wz + i, w.z);
  store_at(a.x + i, r.x), store_at(a.y + i, r.y), store_at(a.z + i, r.z);
  // Predicted velocities at t + dt, from the last force, for the velocity-dependent forces.
  const Vec3T<T> pv = v + hk * f, pw = w + hr * t;
  store_motion(a.motion + i, r, pv, pw);
  const T dx = r.x - load_at<T>(a.x0 + i), dz = r.z - load_at<T>(a.z0 + i);
  acc.max_displacement2 = max_of(acc.max_displacement2, dx * dx + dz * dz);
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
      crossings.push_back({static_cast<std::uint32_t>(b), lane(r.x, k) - dt * lane(v.x, k), z_old,
                           lane(v.x, k) - hk * lane(f.x, k), lane(v.z, k) - hk * lane(f.z, k)});
    }
  }
  // The plates at t + dt.
  const auto near_plate = r.y < rad;  // y = 0; else perhaps y = gap
  const auto touch = or_masks(near_plate, r.y > dom.gap_cm - rad);
  const T zero{}, one = zero + 1.0;
  const AlongY<T> n{select(near_plate, one, -one)};
  const T overlap = select(near_plate, rad - r.y, r.y - (dom.gap_cm - rad));
  const Vec3T<T> u = pv - rad * cross(pw, n);
  Vec3T<T> s{load_at<T>(a.plate_sx + i), load_at<T>(a.plate_sy + i), load_at<T>(a.plate_sz + i)};
  const ContactForceT<T> cf = contact_force(c, n, overlap, u, s, c.plate_friction, dt);
  const Vec3T<T> torque = rad * cross(cf.tangential, n);
  store_at(a.plate_sx + i, select(touch, s.x, zero));
  store_at(a.plate_sy + i, select(touch, s.y, zero));
  store_at(a.plate_sz + i, select(touch, s.z, zero));
  const Vec3T<T> force{select(touch, cf.force.x, zero), select(touch, cf.force.y, zero),
                       select(touch, cf.force.z, zero)};
  store_at(a.fx + i, force.x), store_at(a.fy + i, force.y), store_at(a.fz + i, force.z);
  store_at(a.tx + i, select(touch, torque.x, zero));
  store_at(a.ty + i, select(touch, torque.y, zero));
  store_at(a.tz + i, select(touch, torque.z, zero));
  acc.plate_load = acc.plate_load - force;
  acc.max_overlap = max_of(acc.max_overlap, select(touch, overlap, zero));
}

// A drift pass's accumulators, into its outcome.
[[gnu::always_inline]] inline void reduce_into(DriftOutcome& out,
                                               const DriftAccumulator<double>& a) {
  out.max_displacement2 = std::max(out.max_displacement2, a.max_displacement2);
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
                                      a.max_overlap[k],
                                      {a.plate_load.x[k], a.plate_load.y[k], a.plate_load.z[k]}});
  }
}

// One bead's pair loads, summed in its incidence order, as the rows (force, 0) and (torque, 0).
struct PairSum {
  Lanes force{}, torque{};
};

[[gnu::always_inline]] inline void add_incidence(PairSum& sum, const PairLoad* load,
                                                 std::uint32_t entry) {
  const PairLoad& l = load[entry >> 1];
  // The partner's force is the owner's, negated: the entry's low bit moved to the sign bits.
  const simd::Mask sign = simd::Mask{} + static_cast<std::int64_t>(std::uint64_t{entry} << 63);
  sum.force += reinterpret_cast<Lanes>(reinterpret_cast<simd::Mask>(simd::load(l.force)) ^ sign);
  sum.torque += simd::load(l.torque);
}

// What the second half-kick needs besides the beads.
struct KickInput {
  const PairLoad* load;
  const std::uint32_t* entry;
  std::size_t width;
  double kick_per_force, kick_per_torque, weight;
};

// Four consecutive beads' pair sums side by side (eight independent chains of additions), as
// lanes.
[[gnu::always_inline]] inline void pair_sums(const KickInput& in, std::size_t i, Vec3T<Lanes>& f,
                                             Vec3T<Lanes>& t) {
  PairSum sum[kLanes];
  for (std::size_t k = 0; k < in.width; ++k) {
    for (int b = 0; b < kLanes; ++b) {
      add_incidence(sum[b], in.load, in.entry[(i + static_cast<std::size_t>(b)) * in.width + k]);
    }
  }
  const Lanes fr[kLanes] = {sum[0].force, sum[1].force, sum[2].force, sum[3].force};
  const Lanes tr[kLanes] = {sum[0].torque, sum[1].torque, sum[2].torque, sum[3].torque};
  Lanes fc[kLanes], tc[kLanes];
  simd::transpose(fr, fc);
  simd::transpose(tr, tc);
  f = {fc[0], fc[1], fc[2]};
  t = {tc[0], tc[1], tc[2]};
}

// The second half-kick of one bead (T = double) or of kLanes consecutive beads (T = Lanes): the
// step's force (plates and walls, then the pairs in incidence order, then the weight) and torque,
// and the velocities at the end of the step. Nothing is stored.
template <typename T>
[[gnu::always_inline]] inline StepLoad<T> kick_block(const KickInput& in, const double* const* f,
                                                     const double* const* t, const double* const* v,
                                                     const double* const* w, std::size_t i) {
  Vec3T<T> pf, pt;
  if constexpr (std::is_same_v<T, double>) {
    PairSum sum;
    for (std::size_t k = 0; k < in.width; ++k)
      add_incidence(sum, in.load, in.entry[i * in.width + k]);
    pf = {sum.force[0], sum.force[1], sum.force[2]};
    pt = {sum.torque[0], sum.torque[1], sum.torque[2]};
  } else {
    pair_sums(in, i, pf, pt);
  }
  StepLoad<T> out;
  out.f = load3_at<T>(f[0], f[1], f[2], i) + pf;
  out.f.z = out.f.z - in.weight;
  out.t = load3_at<T>(t[0], t[1], t[2], i) + pt;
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

// The end of the step of the watched beads that fall in [i, i + lanes).
template <typename T>
[[gnu::always_inline]] inline void report_watched(const StepLoad<T>& s, const BeadArrays& a,
                                                  std::size_t i, const std::uint32_t* watch,
                                                  std::size_t count, std::size_t& next,
                                                  StepEnd* out) {
  constexpr std::size_t lanes = width_of<T>();
  for (; next < count && watch[next] < i + lanes; ++next) {
    const int k = static_cast<int>(watch[next] - i);
    out[next] = {lane(s.v.x, k), lane(s.v.z, k), a.z[watch[next]]};  // z: not yet drifted
  }
}

// How far ahead kick_and_drift asks for its streams: every eighth bead, one cache line of each of
// its 20 arrays of doubles and the 9 lines of eight motion records it writes, 32 beads ahead. The
// paper bed's 44 MB of hot state streams from memory in some two dozen arrays at once, more than
// the hardware's prefetchers follow: 1.2 × 10⁵ beads, one thread, `--scale=0.3`, six pairs run in
// turn on the Zen 5 machine, 52.5–68.6 ns per particle-step without, 46.8–55.0 with (every pair
// faster; 8, 16, 24, 48, 64, 96 and 128 beads ahead gave less, or a slowdown at 128).
constexpr std::size_t kPrefetchAhead = 32;

[[gnu::always_inline]] inline void prefetch_streams(const BeadArrays& b, std::size_t j) {
  for (const double* p : std::initializer_list<const double*>{
           b.x,  b.y,  b.z,  b.vx, b.vy, b.vz,       b.wx,       b.wy,       b.wz, b.fx,
           b.fy, b.fz, b.tx, b.ty, b.tz, b.plate_sx, b.plate_sy, b.plate_sz, b.x0, b.z0}) {
    __builtin_prefetch(p + j);
  }
  const char* motion = reinterpret_cast<const char*>(b.motion + j);
  for (std::size_t line = 0; line < 8 * sizeof(MotionState); line += 64) {
    __builtin_prefetch(motion + line, 1);
  }
}

}  // namespace

SILOFLOW_KERNEL
DriftOutcome drift_and_plates(const ContactConstants& constants, double dt, const Domain& domain,
                              const BeadArrays& beads, std::size_t first, std::size_t last,
                              std::vector<CrossingCandidate>& crossings) {
  const ContactConstants c = constants;  // in registers (see pair_forces)
  DriftAccumulator<Lanes> lanes;
  DriftAccumulator<double> tail;
  std::optional<std::size_t> first_outside;
  std::size_t i = first;
  for (; i + kLanes <= last; i += kLanes) {
    drift_block(c, dt, domain, beads, i, load_step<Lanes>(beads, i), lanes, crossings,
                first_outside);
  }
  for (; i < last; ++i) {
    drift_block(c, dt, domain, beads, i, load_step<double>(beads, i), tail, crossings,
                first_outside);
  }
  DriftOutcome out;
  reduce_into(out, lanes), reduce_into(out, tail);
  out.first_outside = first_outside;
  return out;
}

SILOFLOW_KERNEL
void second_half_kick(const Domain& domain, const BeadArrays& a, const PairArrays& pairs,
                      const IncidenceTable& incidences, double weight, std::size_t first,
                      std::size_t last, const std::uint32_t* watch, std::size_t watch_count,
                      StepEnd* watched) {
  const KickInput in{pairs.load.data(),     incidences.entry.data(), incidences.width,
                     domain.kick_per_force, domain.kick_per_torque,  weight};
  double* const f[3] = {a.fx, a.fy, a.fz};
  double* const t[3] = {a.tx, a.ty, a.tz};
  double* const v[3] = {a.vx, a.vy, a.vz};
  double* const w[3] = {a.wx, a.wy, a.wz};
  std::size_t next_watched = 0;
  std::size_t i = first;
  for (; i + kLanes <= last; i += kLanes) {
    const StepLoad<Lanes> end = kick_block<Lanes>(in, f, t, v, w, i);
    report_watched(end, a, i, watch, watch_count, next_watched, watched);
    store_step(f, t, v, w, i, end);
  }
  for (; i < last; ++i) {
    const StepLoad<double> end = kick_block<double>(in, f, t, v, w, i);
    report_watched(end, a, i, watch, watch_count, next_watched, watched);
    store_step(f, t, v, w, i, end);
  }
}

SILOFLOW_KERNEL
DriftOutcome kick_and_drift(const ContactConstants& constants, double dt, const Domain& domain,
                            const BeadArrays& beads, const PairArrays& pairs,
                            const IncidenceTable& incidences, double weight, std::size_t first,
                            std::size_t last, const std::uint32_t* watch, std::size_t watch_count,
                            StepEnd* watched, std::vector<CrossingCandidate>& crossings) {
  const ContactConstants c = constants;  // in registers (see pair_forces)
  const KickInput in{pairs.load.data(),     incidences.entry.data(), incidences.width,
                     domain.kick_per_force, domain.kick_per_torque,  weight};
  const double* const f[3] = {beads.fx, beads.fy, beads.fz};
  const double* const t[3] = {beads.tx, beads.ty, beads.tz};
  const double* const v[3] = {beads.vx, beads.vy, beads.vz};
  const double* const w[3] = {beads.wx, beads.wy, beads.wz};
  DriftAccumulator<Lanes> lanes;
  DriftAccumulator<double> tail;
  std::optional<std::size_t> first_outside;
  std::size_t next_watched = 0;
  std::size_t i = first;
  for (; i + kLanes <= last; i += kLanes) {
    if ((i & 7) == 0 && i + kPrefetchAhead < last) prefetch_streams(beads, i + kPrefetchAhead);
    const StepLoad<Lanes> end = kick_block<Lanes>(in, f, t, v, w, i);
    report_watched(end, beads, i, watch, watch_count, next_watched, watched);
    drift_block(c, dt, domain, beads, i, end, lanes, crossings, first_outside);
  }
  for (; i < last; ++i) {
    const StepLoad<double> end = kick_block<double>(in, f, t, v, w, i);
    report_watched(end, beads, i, watch, watch_count, next_watched, watched);
    drift_block(c, dt, domain, beads, i, end, tail, crossings, first_outside);
  }
  DriftOutcome out;
  reduce_into(out, lanes), reduce_into(out, tail);
  out.first_outside = first_outside;
  return out;
}

}  // namespace siloflow::dem
