// How the lane kernels are compiled: on x86-64 three times (AVX-512, AVX2, the baseline), the
// loader picking one for the machine; all give the same numbers (IEEE operations lane by lane, no
// contraction). The sanitizer builds keep one: the loader runs a clone's resolver before the
// thread sanitizer's runtime is up, which crashes at start.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define SILOFLOW_KERNEL __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define SILOFLOW_KERNEL
#endif
