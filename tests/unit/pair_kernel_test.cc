// The pair kernel's two forms, four and eight pairs a block (core/dem/force_kernels.h), give
// bitwise the same springs, loads and largest overlap: which one runs depends on the CPU, and a
// run's result must not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "core/dem/force_kernels.h"
#include "core/dem/kernel_target.h"
#include "core/dem/material.h"

namespace siloflow {
namespace {

using dem::MotionState;
using dem::PairArrays;
using dem::PairLoad;

// Pairs of beads a little closer or farther than a diameter, in random directions, with random
// velocities and springs: touching, sliding, sticking and apart, all in one list. 203 pairs, so
// both forms run full blocks, blocks alone and a tail.
struct PairCase {
  std::vector<MotionState> motion;
  PairArrays pairs;

  explicit PairCase(std::size_t count) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double d = 0.1;
    for (std::size_t p = 0; p < count; ++p) {
      const double dx = unit(rng), dy = 0.2 * unit(rng), dz = unit(rng);
      const double scale = d * (1.0 + 0.05 * unit(rng)) / std::sqrt(dx * dx + dy * dy + dz * dz);
      const double x = 0.3 * static_cast<double>(p);
      motion.push_back({x, 0.06, 0.0, 20 * unit(rng), unit(rng), 20 * unit(rng), 300 * unit(rng),
                        300 * unit(rng), 300 * unit(rng)});
      motion.push_back({x + scale * dx, 0.06 + scale * dy, scale * dz, 20 * unit(rng), unit(rng),
                        20 * unit(rng), 300 * unit(rng), 300 * unit(rng), 300 * unit(rng)});
    }
    pairs.resize(count);
    for (std::size_t p = 0; p < count; ++p) {
      pairs.owner[p] = static_cast<std::uint32_t>(2 * p);
      pairs.partner[p] = static_cast<std::uint32_t>(2 * p + 1);
      for (auto& spring : pairs.spring) spring[p] = 2e-4 * unit(rng);
    }
  }
};

TEST(PairKernel, FourAndEightLanesGiveBitwiseTheSameContacts) {
  // Where the build compiles the eight-lane form for AVX-512, only a CPU with it can run it; the
  // other builds (the sanitizers') compile it for the baseline, and it runs anywhere.
  if (SILOFLOW_EIGHT_LANES_BY_CPU && !dem::pair_kernel_has_eight_lanes()) {
    GTEST_SKIP() << "this CPU has no AVX-512 for the eight-lane pair kernel";
  }
  const dem::ContactConstants c = dem::derive_contact_constants(dem::BeadMaterial{});
  const double dt = c.collision_time_s / 50.0;
  const std::size_t count = 203;
  PairCase four(count), eight(count);
  std::vector<PairLoad> load_four(count), load_eight(count);
  // From pair 1: the blocks then start off the arrays' first element, as a thread's range does.
  const double overlap_four = dem::pair_forces_four_lanes(c, dt, four.motion.data(), four.pairs, 1,
                                                          count, load_four.data());
  const double overlap_eight = dem::pair_forces_eight_lanes(c, dt, eight.motion.data(), eight.pairs,
                                                            1, count, load_eight.data());
  EXPECT_GT(overlap_four, 0.0);
  EXPECT_EQ(std::memcmp(&overlap_four, &overlap_eight, sizeof(double)), 0);
  int touching = 0;
  for (std::size_t p = 1; p < count; ++p) {
    const PairLoad& a = load_four[p - 1];
    const PairLoad& b = load_eight[p - 1];
    EXPECT_EQ(std::memcmp(a.force, b.force, sizeof a.force), 0) << "pair " << p;
    EXPECT_EQ(std::memcmp(a.torque, b.torque, sizeof a.torque), 0) << "pair " << p;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(std::memcmp(&four.pairs.spring[k][p], &eight.pairs.spring[k][p], sizeof(double)), 0)
          << "pair " << p << " spring " << k;
    }
    touching += a.force[0] != 0.0 || a.force[2] != 0.0;
  }
  // Half the pairs are closer than d: the comparison covers contacts, not only zeros.
  EXPECT_GT(touching, static_cast<int>(count) / 4);
}

}  // namespace
}  // namespace siloflow
