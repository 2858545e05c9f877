// The kernels of force_kernels.h: each call to the form compiled for the best instruction set the
// CPU runs (kernel_isa.h).
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

#include "core/dem/force_kernels.h"
#include "core/dem/kernel_isa.h"

namespace siloflow::dem {

namespace {

KernelIsa cpu_kernel_isa() {
#if SILOFLOW_KERNELS_PER_ISA
  // x86-64-v4's AVX-512 subsets, by name: clang's builtin knows no level names.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl")) {
    return KernelIsa::kAvx512;
  }
  if (__builtin_cpu_supports("avx2")) return KernelIsa::kAvx2;
#endif
  return KernelIsa::kBaseline;
}

// The CPU's set, or a smaller one named in SILOFLOW_KERNELS (to time or test it on this CPU).
KernelIsa detect_kernel_isa() {
  const KernelIsa cpu = cpu_kernel_isa();
  const char* asked = std::getenv("SILOFLOW_KERNELS");
  if (asked == nullptr || *asked == '\0') return cpu;
  const std::string name = asked;
  KernelIsa cap;
  if (name == "avx512") {
    cap = KernelIsa::kAvx512;
  } else if (name == "avx2") {
    cap = KernelIsa::kAvx2;
  } else if (name == "baseline") {
    cap = KernelIsa::kBaseline;
  } else {
    // A tuning knob, not a run's input: said once, and the CPU's set used, rather than stopping
    // a server or a worker.
    std::fprintf(stderr,
                 "siloflow: SILOFLOW_KERNELS is '%s', not avx512, avx2 or baseline: ignored\n",
                 name.c_str());
    return cpu;
  }
  return static_cast<int>(cap) < static_cast<int>(cpu) ? cap : cpu;
}

// The pair kernel's blocks are eight pairs where the units are 512 bits wide (simd.h).
constexpr bool eight_lanes_for(KernelIsa isa) {
  return isa == KernelIsa::kAvx512;
}

// call(set) with kernel_isa() as a compile-time constant: the kernels' forms for the other sets
// are only named where the build made them.
template <KernelIsa I>
using IsaTag = std::integral_constant<KernelIsa, I>;
template <typename Call>
decltype(auto) with_kernel_isa(Call call) {
#if SILOFLOW_KERNELS_PER_ISA
  switch (kernel_isa()) {
    case KernelIsa::kAvx512:
      return call(IsaTag<KernelIsa::kAvx512>{});
    case KernelIsa::kAvx2:
      return call(IsaTag<KernelIsa::kAvx2>{});
    case KernelIsa::kBaseline:
      break;
  }
#endif
  return call(IsaTag<KernelIsa::kBaseline>{});
}

}  // namespace

KernelIsa kernel_isa() {
  static const KernelIsa isa = detect_kernel_isa();
  return isa;
}

double pair_forces_four_lanes(const ContactConstants& c, double dt, const MotionState* motion,
                              PairArrays& pairs, std::size_t first, std::size_t last,
                              PairLoad* load) {
  return with_kernel_isa([&](auto isa) {
    return pair_forces_four_lanes<decltype(isa)::value>(c, dt, motion, pairs, first, last, load);
  });
}

double pair_forces_eight_lanes(const ContactConstants& c, double dt, const MotionState* motion,
                               PairArrays& pairs, std::size_t first, std::size_t last,
                               PairLoad* load) {
  return with_kernel_isa([&](auto isa) {
    return pair_forces_eight_lanes<decltype(isa)::value>(c, dt, motion, pairs, first, last, load);
  });
}

bool pair_kernel_has_eight_lanes() {
  return eight_lanes_for(kernel_isa());
}

double pair_forces(const ContactConstants& c, double dt, const MotionState* motion,
                   PairArrays& pairs, std::size_t first, std::size_t last, PairLoad* load) {
  return with_kernel_isa([&](auto isa) {
    if constexpr (eight_lanes_for(decltype(isa)::value)) {
      return pair_forces_eight_lanes<decltype(isa)::value>(c, dt, motion, pairs, first, last, load);
    } else {
      return pair_forces_four_lanes<decltype(isa)::value>(c, dt, motion, pairs, first, last, load);
    }
  });
}

DriftOutcome drift(double dt, const Domain& domain, const BeadArrays& beads, std::size_t first,
                   std::size_t last, std::vector<CrossingCandidate>& crossings) {
  return with_kernel_isa([&](auto isa) {
    return drift<decltype(isa)::value>(dt, domain, beads, first, last, crossings);
  });
}

DriftOutcome second_half_kick(const ContactConstants& c, double dt, const Domain& domain,
                              const BeadArrays& beads, const PairArrays& pairs,
                              const IncidenceTable& incidences, const KickExtras& extras,
                              std::size_t first, std::size_t last, const Watch& watch) {
  return with_kernel_isa([&](auto isa) {
    return second_half_kick<decltype(isa)::value>(c, dt, domain, beads, pairs, incidences, extras,
                                                  first, last, watch);
  });
}

DriftOutcome kick_and_drift(const ContactConstants& c, double dt, const Domain& domain,
                            const BeadArrays& beads, const PairArrays& pairs,
                            const IncidenceTable& incidences, const KickExtras& extras,
                            std::size_t first, std::size_t last, const Watch& watch,
                            std::vector<CrossingCandidate>& crossings) {
  return with_kernel_isa([&](auto isa) {
    return kick_and_drift<decltype(isa)::value>(c, dt, domain, beads, pairs, incidences, extras,
                                                first, last, watch, crossings);
  });
}

}  // namespace siloflow::dem
