// Motion records (force_kernels.h) as rows of four doubles, and four of them as lanes (simd.h),
// for the kernels that read a bead's position and predicted velocities: the pair kernel combines
// two records' rows before it transposes them, the bead kernels take four consecutive records.
#pragma once

#include <cstddef>
#include <cstring>

#include "core/dem/force_kernels.h"
#include "core/dem/simd.h"
#include "core/dem/vec3.h"

namespace siloflow::dem {

// One bead's (T = double) or kLanes beads' (T = simd::Lanes) record: position, predicted velocity
// and angular velocity.
template <typename T>
struct MotionT {
  Vec3T<T> r, v, w;
};
using MotionLanes = MotionT<simd::Lanes>;

// 32 bytes of a motion record from `offset`, as lanes.
[[gnu::always_inline]] inline simd::Lanes record_lanes(const MotionState& m, std::size_t offset) {
  simd::Lanes v;
  std::memcpy(&v, reinterpret_cast<const unsigned char*>(&m) + offset, sizeof v);
  return v;
}

// Two four-double loads per record and two transposes, instead of 36 single loads. The rows are
// loaded as values, not into an array element by element: on AVX2 the element-wise form went
// through the stack (120 → 111 ns per particle-step on Zen 1).
[[gnu::always_inline]] inline MotionLanes motion_lanes(const MotionState& a, const MotionState& b,
                                                       const MotionState& c, const MotionState& d) {
  using simd::kLanes;
  using simd::Lanes;
  static_assert(sizeof(MotionState) == 9 * sizeof(double));
  constexpr std::size_t kHigh = offsetof(MotionState, vy);
  const Lanes lo[kLanes] = {record_lanes(a, 0), record_lanes(b, 0), record_lanes(c, 0),
                            record_lanes(d, 0)};  // x y z vx
  const Lanes hi[kLanes] = {record_lanes(a, kHigh), record_lanes(b, kHigh), record_lanes(c, kHigh),
                            record_lanes(d, kHigh)};  // vy vz wx wy
  Lanes c0[kLanes], c1[kLanes];
  simd::transpose(lo, c0);
  simd::transpose(hi, c1);
  return {
      {c0[0], c0[1], c0[2]}, {c0[3], c1[0], c1[1]}, {c1[2], c1[3], Lanes{a.wz, b.wz, c.wz, d.wz}}};
}

}  // namespace siloflow::dem
