// Lanes of doubles for the contact kernels (GCC/Clang vector extensions): four contacts at once,
// each lane computed with exactly the scalar code's IEEE operations (no fused multiply-add: the
// build turns contraction off), so a contact's result does not depend on the lane it fell in or on
// the instruction set the kernel was compiled for.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "worker/dem/vec3.h"

namespace siloflow::dem {
namespace simd {

inline constexpr int kLanes = 4;
using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
using Mask = std::int64_t __attribute__((vector_size(kLanes * sizeof(double))));

inline Lanes splat(double v) {
  return Lanes{} + v;
}
inline Lanes load(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(double* p, Lanes v) {
  std::memcpy(p, &v, sizeof v);
}
// One field of kLanes records (an array of structs), by index.
template <typename Record>
inline Lanes gather(const Record* records, const std::uint32_t* index, double Record::*field) {
  Lanes v;
  for (int k = 0; k < kLanes; ++k) v[k] = records[index[k]].*field;
  return v;
}

inline double max_lane(Lanes a) {
  double m = a[0];
  for (int k = 1; k < kLanes; ++k) m = m < a[k] ? a[k] : m;
  return m;
}

}  // namespace simd

// Beside the scalar forms (vec3.h), where the kernels' templates find them.
inline simd::Lanes select(simd::Mask condition, simd::Lanes a, simd::Lanes b) {
  return condition ? a : b;
}
inline simd::Lanes max_of(simd::Lanes a, simd::Lanes b) {
  return a < b ? b : a;
}
inline simd::Lanes sqrt_of(simd::Lanes a) {
  simd::Lanes r;
  for (int k = 0; k < simd::kLanes; ++k) r[k] = std::sqrt(a[k]);
  return r;
}

}  // namespace siloflow::dem
