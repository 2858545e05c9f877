// The instruction sets this build compiled the kernels for that the CPU runs
// (core/dem/kernel_isa.h), for tests that call each set's form of a kernel directly.
#pragma once

#include <type_traits>

#include "core/dem/kernel_isa.h"

namespace siloflow::testing {

template <dem::KernelIsa I>
using KernelIsaTag = std::integral_constant<dem::KernelIsa, I>;

// Calls f(tag, name) for each such set, the baseline first; a set is a compile-time constant,
// decltype(tag)::value. Returns how many it called.
template <typename F>
int for_each_kernel_isa(F f) {
  int called = 0;
  const auto one = [&](auto tag, const char* name) {
    if (static_cast<int>(decltype(tag)::value) > static_cast<int>(dem::kernel_isa())) return;
    f(tag, name);
    ++called;
  };
  one(KernelIsaTag<dem::KernelIsa::kBaseline>{}, "baseline");
#if SILOFLOW_KERNELS_PER_ISA
  one(KernelIsaTag<dem::KernelIsa::kAvx2>{}, "AVX2");
  one(KernelIsaTag<dem::KernelIsa::kAvx512>{}, "AVX-512");
#endif
  return called;
}

}  // namespace siloflow::testing
