// How the lane kernels are compiled: on x86-64 three times (AVX-512, AVX2, the baseline), the
// loader picking one for the machine; all give the same numbers (IEEE operations lane by lane, no
// contraction). The pair kernel also has an eight-lane form (SILOFLOW_EIGHT_LANE_KERNEL), compiled
// for AVX-512 and chosen at run time where the CPU has it (SILOFLOW_EIGHT_LANES_BY_CPU). The
// sanitizer builds keep one of each, for the baseline, and four lanes: the loader runs a clone's
// resolver before the thread sanitizer's runtime is up, which crashes at start.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define SILOFLOW_KERNEL __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
// The pair kernel's eight-lane form, compiled for AVX-512 only (force_kernels.h): without 512-bit
// registers, eight-lane vectors run two to three times slower than four-lane ones.
#define SILOFLOW_EIGHT_LANE_KERNEL __attribute__((target("arch=x86-64-v4")))
#define SILOFLOW_EIGHT_LANES_BY_CPU 1
#else
#define SILOFLOW_KERNEL
#define SILOFLOW_EIGHT_LANE_KERNEL
#define SILOFLOW_EIGHT_LANES_BY_CPU 0
#endif
