// Lanes of doubles for the contact kernels (GCC vector extensions): four contacts at once,
// each lane computed with exactly the scalar code's IEEE operations (no fused multiply-add: the
// build turns contraction off), so a contact's result does not depend on the lane it fell in or on
// the instruction set the kernel was compiled for.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/dem/vec3.h"

namespace siloflow::dem {
namespace simd {

// Everything that takes or returns lanes is always inlined: a function left out of line would be
// compiled once for the baseline instruction set and pass its lanes through memory, whatever
// clone of a kernel calls it.

inline constexpr int kLanes = 4;
using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
using Mask = std::int64_t __attribute__((vector_size(kLanes * sizeof(double))));

[[gnu::always_inline]] inline Lanes splat(double v) {
  return Lanes{} + v;
}
[[gnu::always_inline]] inline Lanes load(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(double* p, Lanes v) {
  std::memcpy(p, &v, sizeof v);
}

// GCC's __builtin_shuffle takes a mask vector, clang's __builtin_shufflevector constant indices:
// the same exact shuffle under either (clang builds the fuzzer and the thread-sanitizer tests).
#if defined(__clang__)
#define SILOFLOW_SHUFFLE(a, b, i0, i1, i2, i3) __builtin_shufflevector(a, b, i0, i1, i2, i3)
#else
#define SILOFLOW_SHUFFLE(a, b, i0, i1, i2, i3) __builtin_shuffle(a, b, Mask{i0, i1, i2, i3})
#endif

// Four rows of four doubles to four columns: row k's element c lands in lane k of column c.
[[gnu::always_inline]] inline void transpose(const Lanes (&row)[kLanes], Lanes (&column)[kLanes]) {
  static_assert(kLanes == 4, "the transpose is written for four lanes");
  const Lanes t0 = SILOFLOW_SHUFFLE(row[0], row[1], 0, 4, 2, 6);
  const Lanes t1 = SILOFLOW_SHUFFLE(row[0], row[1], 1, 5, 3, 7);
  const Lanes t2 = SILOFLOW_SHUFFLE(row[2], row[3], 0, 4, 2, 6);
  const Lanes t3 = SILOFLOW_SHUFFLE(row[2], row[3], 1, 5, 3, 7);
  column[0] = SILOFLOW_SHUFFLE(t0, t2, 0, 1, 4, 5);
  column[1] = SILOFLOW_SHUFFLE(t1, t3, 0, 1, 4, 5);
  column[2] = SILOFLOW_SHUFFLE(t0, t2, 2, 3, 6, 7);
  column[3] = SILOFLOW_SHUFFLE(t1, t3, 2, 3, 6, 7);
}
#undef SILOFLOW_SHUFFLE

[[gnu::always_inline]] inline double max_lane(Lanes a) {
  double m = a[0];
  for (int k = 1; k < kLanes; ++k) m = m < a[k] ? a[k] : m;
  return m;
}

// N blocks of lanes in lockstep, operation by operation: the contact law is one long chain of
// dependent square roots, divisions and products, and interleaving independent chains in the
// instruction stream lets the core overlap their latencies.
template <int N>
struct Pack {
  static constexpr int size = N;
  Lanes v[N];
};
template <int N>
struct PackMask {
  Mask v[N];
};

// Block by block: Pack op Pack, double op Pack and Pack op double, giving a Result (Pack for
// arithmetic, PackMask for comparisons).
#define SILOFLOW_PACK_OPERATOR(op, Result)                                    \
  template <int N>                                                            \
  [[gnu::always_inline]] inline Result<N> operator op(Pack<N> a, Pack<N> b) { \
    Result<N> r;                                                              \
    for (int k = 0; k < N; ++k) r.v[k] = a.v[k] op b.v[k];                    \
    return r;                                                                 \
  }                                                                           \
  template <int N>                                                            \
  [[gnu::always_inline]] inline Result<N> operator op(double a, Pack<N> b) {  \
    Result<N> r;                                                              \
    for (int k = 0; k < N; ++k) r.v[k] = a op b.v[k];                         \
    return r;                                                                 \
  }                                                                           \
  template <int N>                                                            \
  [[gnu::always_inline]] inline Result<N> operator op(Pack<N> a, double b) {  \
    Result<N> r;                                                              \
    for (int k = 0; k < N; ++k) r.v[k] = a.v[k] op b;                         \
    return r;                                                                 \
  }
SILOFLOW_PACK_OPERATOR(+, Pack)
SILOFLOW_PACK_OPERATOR(-, Pack)
SILOFLOW_PACK_OPERATOR(*, Pack)
SILOFLOW_PACK_OPERATOR(/, Pack)
SILOFLOW_PACK_OPERATOR(<, PackMask)
SILOFLOW_PACK_OPERATOR(>, PackMask)
SILOFLOW_PACK_OPERATOR(<=, PackMask)
SILOFLOW_PACK_OPERATOR(>=, PackMask)
#undef SILOFLOW_PACK_OPERATOR

template <int N>
[[gnu::always_inline]] inline Pack<N> operator-(Pack<N> a) {
  Pack<N> r;
  for (int k = 0; k < N; ++k) r.v[k] = -a.v[k];
  return r;
}

// N × kLanes consecutive doubles as a Pack, and back.
template <int N>
[[gnu::always_inline]] inline Pack<N> load_pack(const double* p) {
  Pack<N> r;
  for (int k = 0; k < N; ++k) r.v[k] = load(p + k * kLanes);
  return r;
}
template <int N>
[[gnu::always_inline]] inline void store(double* p, Pack<N> v) {
  for (int k = 0; k < N; ++k) store(p + k * kLanes, v.v[k]);
}

}  // namespace simd

// Beside the scalar forms (vec3.h), where the kernels' templates find them.
[[gnu::always_inline]] inline simd::Lanes select(simd::Mask condition, simd::Lanes a,
                                                 simd::Lanes b) {
  return condition ? a : b;
}
[[gnu::always_inline]] inline simd::Lanes max_of(simd::Lanes a, simd::Lanes b) {
  return a < b ? b : a;
}
[[gnu::always_inline]] inline simd::Lanes sqrt_of(simd::Lanes a) {
  simd::Lanes r;
  for (int k = 0; k < simd::kLanes; ++k) r[k] = std::sqrt(a[k]);
  return r;
}

template <int N>
[[gnu::always_inline]] inline simd::Pack<N> select(simd::PackMask<N> condition, simd::Pack<N> a,
                                                   simd::Pack<N> b) {
  simd::Pack<N> r;
  for (int k = 0; k < N; ++k) r.v[k] = select(condition.v[k], a.v[k], b.v[k]);
  return r;
}
template <int N>
[[gnu::always_inline]] inline simd::Pack<N> max_of(simd::Pack<N> a, simd::Pack<N> b) {
  simd::Pack<N> r;
  for (int k = 0; k < N; ++k) r.v[k] = max_of(a.v[k], b.v[k]);
  return r;
}
template <int N>
[[gnu::always_inline]] inline simd::Pack<N> sqrt_of(simd::Pack<N> a) {
  simd::Pack<N> r;
  for (int k = 0; k < N; ++k) r.v[k] = sqrt_of(a.v[k]);
  return r;
}

}  // namespace siloflow::dem
