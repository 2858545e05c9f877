#include "worker/dem/force_kernels.h"

#include <algorithm>

#include "worker/dem/contact_law.h"
#include "worker/dem/simd.h"

// On x86-64 the loops are compiled twice, for AVX2 and for the baseline, and the loader picks one;
// both give the same numbers (IEEE operations lane by lane, no contraction).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define SILOFLOW_KERNEL __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define SILOFLOW_KERNEL
#endif

namespace siloflow::dem {

using simd::kLanes;
using simd::Lanes;

void PairArrays::resize(std::size_t pairs) {
  owner.resize(pairs);
  partner.resize(pairs);
  for (auto* group : {&spring, &force, &torque}) {
    for (auto& a : *group) a.resize(pairs);
  }
}

std::size_t PairArrays::bytes() const {
  return (owner.capacity() + partner.capacity()) * sizeof(std::uint32_t) +
         9 * spring[0].capacity() * sizeof(double);
}

namespace {

inline Vec3T<Lanes> select3(simd::Mask m, Vec3T<Lanes> a, Vec3T<Lanes> b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

inline Vec3T<Lanes> load3(const std::array<double*, 3>& a, std::size_t at) {
  return {simd::load(a[0] + at), simd::load(a[1] + at), simd::load(a[2] + at)};
}

inline void store3(const std::array<double*, 3>& a, std::size_t at, Vec3T<Lanes> v) {
  simd::store(a[0] + at, v.x), simd::store(a[1] + at, v.y), simd::store(a[2] + at, v.z);
}

struct Gathered {
  Vec3T<Lanes> r, v, w;
};

inline Gathered gather(const MotionState* m, const std::uint32_t* index) {
  using M = MotionState;
  return {
      {simd::gather(m, index, &M::x), simd::gather(m, index, &M::y), simd::gather(m, index, &M::z)},
      {simd::gather(m, index, &M::vx), simd::gather(m, index, &M::vy),
       simd::gather(m, index, &M::vz)},
      {simd::gather(m, index, &M::wx), simd::gather(m, index, &M::wy),
       simd::gather(m, index, &M::wz)}};
}

// kLanes pairs: owners and partners by index, springs and outputs at `at` in the arrays.
inline void pair_block(const ContactConstants& c, double dt, const MotionState* motion,
                       const std::uint32_t* owner, const std::uint32_t* partner,
                       const std::array<double*, 3>& spring, const std::array<double*, 3>& force,
                       const std::array<double*, 3>& torque, std::size_t at, Lanes& max_overlap) {
  const double d = c.diameter_cm, rad = c.radius_cm;
  const Gathered i = gather(motion, owner), j = gather(motion, partner);
  const Vec3T<Lanes> dr = i.r - j.r;
  const Lanes r2 = dot(dr, dr);
  const auto contact = r2 < d * d;
  const Lanes r = sqrt_of(select(contact, r2, simd::splat(d * d)));
  const Vec3T<Lanes> n = (1.0 / r) * dr;
  const Lanes overlap = d - r;
  const Vec3T<Lanes> v = (i.v - j.v) - rad * cross(i.w + j.w, n);
  Vec3T<Lanes> s = load3(spring, at);
  const ContactForceT<Lanes> f = contact_force(c, n, overlap, v, s, c.friction, dt);
  const Vec3T<Lanes> t = rad * cross(f.tangential, n);
  const Vec3T<Lanes> none{};
  store3(spring, at, select3(contact, s, none));
  store3(force, at, select3(contact, f.force, none));
  store3(torque, at, select3(contact, t, none));
  max_overlap = max_of(max_overlap, select(contact, overlap, Lanes{}));
}

// kLanes beads from `first` against the plates.
inline void plate_block(const ContactConstants& c, double dt, double gap, const MotionState* motion,
                        const std::uint32_t* index, const PlateArrays& p, std::size_t at,
                        Lanes& max_overlap, Vec3T<Lanes>& load) {
  const double rad = c.radius_cm;
  const Gathered b = gather(motion, index);
  const auto near_plate = b.r.y < rad;  // y = 0; else perhaps y = gap
  const auto touch = near_plate | (b.r.y > gap - rad);
  const Lanes zero{};
  const Vec3T<Lanes> n{zero, select(near_plate, simd::splat(1.0), simd::splat(-1.0)), zero};
  const Lanes overlap = select(near_plate, rad - b.r.y, b.r.y - (gap - rad));
  const Vec3T<Lanes> v = b.v - rad * cross(b.w, n);
  Vec3T<Lanes> s = load3(p.spring, at);
  const ContactForceT<Lanes> f = contact_force(c, n, overlap, v, s, c.plate_friction, dt);
  const Vec3T<Lanes> none{}, force = select3(touch, f.force, none);
  store3(p.spring, at, select3(touch, s, none));
  store3(p.force, at, force);
  store3(p.torque, at, select3(touch, rad * cross(f.tangential, n), none));
  load = load - force;
  max_overlap = max_of(max_overlap, select(touch, overlap, zero));
}

// The last, partial block of a loop: the missing lanes repeat the last element and are not
// written back.
template <std::size_t Arrays>
struct Tail {
  std::uint32_t index[2][kLanes];
  double buffer[Arrays][3][kLanes];
  std::array<double*, 3> lanes(std::size_t a) { return {buffer[a][0], buffer[a][1], buffer[a][2]}; }
};

}  // namespace

SILOFLOW_KERNEL
double pair_forces(const ContactConstants& constants, double dt, const MotionState* motion,
                   PairArrays& pairs, std::size_t first, std::size_t last) {
  // A local copy: the compiler then knows the stores below cannot change the constants and keeps
  // them in registers instead of reloading them for every block.
  const ContactConstants c = constants;
  const std::array<double*, 3> spring{pairs.spring[0].data(), pairs.spring[1].data(),
                                      pairs.spring[2].data()};
  const std::array<double*, 3> force{pairs.force[0].data(), pairs.force[1].data(),
                                     pairs.force[2].data()};
  const std::array<double*, 3> torque{pairs.torque[0].data(), pairs.torque[1].data(),
                                      pairs.torque[2].data()};
  const std::uint32_t* owner = pairs.owner.data();
  const std::uint32_t* partner = pairs.partner.data();
  Lanes max_overlap{};
  std::size_t p = first;
  for (; p + kLanes <= last; p += kLanes) {
    pair_block(c, dt, motion, owner + p, partner + p, spring, force, torque, p, max_overlap);
  }
  if (p < last) {
    Tail<3> tail;
    const std::size_t count = last - p;
    for (std::size_t k = 0; k < static_cast<std::size_t>(kLanes); ++k) {
      const std::size_t q = p + std::min(k, count - 1);
      tail.index[0][k] = owner[q], tail.index[1][k] = partner[q];
      for (int a = 0; a < 3; ++a) tail.buffer[0][a][k] = spring[a][q];
    }
    pair_block(c, dt, motion, tail.index[0], tail.index[1], tail.lanes(0), tail.lanes(1),
               tail.lanes(2), 0, max_overlap);
    for (std::size_t k = 0; k < count; ++k) {
      for (int a = 0; a < 3; ++a) {
        spring[a][p + k] = tail.buffer[0][a][k];
        force[a][p + k] = tail.buffer[1][a][k];
        torque[a][p + k] = tail.buffer[2][a][k];
      }
    }
  }
  return simd::max_lane(max_overlap);
}

SILOFLOW_KERNEL
double plate_forces(const ContactConstants& constants, double dt, double gap_cm,
                    const MotionState* motion, const PlateArrays& plates, std::size_t first,
                    std::size_t last, std::array<double, 3>& load) {
  const ContactConstants c = constants;  // in registers (see pair_forces)
  Lanes max_overlap{};
  Vec3T<Lanes> sum{};
  std::size_t i = first;
  std::uint32_t index[kLanes];
  for (; i + kLanes <= last; i += kLanes) {
    for (int k = 0; k < kLanes; ++k) index[k] = static_cast<std::uint32_t>(i + k);
    plate_block(c, dt, gap_cm, motion, index, plates, i, max_overlap, sum);
  }
  if (i < last) {
    Tail<3> tail;
    const std::size_t count = last - i;
    for (std::size_t k = 0; k < static_cast<std::size_t>(kLanes); ++k) {
      const std::size_t q = i + std::min(k, count - 1);
      tail.index[0][k] = static_cast<std::uint32_t>(q);
      for (int a = 0; a < 3; ++a) tail.buffer[0][a][k] = plates.spring[a][q];
    }
    const PlateArrays local{tail.lanes(0), tail.lanes(1), tail.lanes(2)};
    Vec3T<Lanes> part{};
    plate_block(c, dt, gap_cm, motion, tail.index[0], local, 0, max_overlap, part);
    for (std::size_t k = 0; k < count; ++k) {
      for (int a = 0; a < 3; ++a) {
        plates.spring[a][i + k] = tail.buffer[0][a][k];
        plates.force[a][i + k] = tail.buffer[1][a][k];
        plates.torque[a][i + k] = tail.buffer[2][a][k];
      }
      sum.x[0] -= tail.buffer[1][0][k], sum.y[0] -= tail.buffer[1][1][k];
      sum.z[0] -= tail.buffer[1][2][k];
    }
  }
  for (int k = 0; k < kLanes; ++k) {
    load[0] += sum.x[k], load[1] += sum.y[k], load[2] += sum.z[k];
  }
  return simd::max_lane(max_overlap);
}

}  // namespace siloflow::dem
