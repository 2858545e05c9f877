// The pair kernel's two forms, four and eight pairs a block (core/dem/force_kernels.h), give
// bitwise the same springs, loads and largest overlap: which one runs depends on the CPU, and a
// run's result must not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/dem/force_kernels.h"
#include "core/dem/kernel_isa.h"
#include "core/dem/material.h"
#include "tests/unit/kernel_isas.h"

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

using Kernel = double (*)(const dem::ContactConstants&, double, const MotionState*, PairArrays&,
                          std::size_t, std::size_t, PairLoad*);

// One form of the kernel on a fresh case, from pair 1: the blocks then start off the arrays'
// first element, as a thread's range does.
struct PairRun {
  PairCase pairs;
  std::vector<PairLoad> load;
  double overlap;
  PairRun(Kernel kernel, std::size_t count) : pairs(count), load(count) {
    const dem::ContactConstants c = dem::derive_contact_constants(dem::BeadMaterial{});
    overlap = kernel(c, c.collision_time_s / 50.0, pairs.motion.data(), pairs.pairs, 1, count,
                     load.data());
  }
};

// b gives a's springs, loads and largest overlap to the bit; returns how many pairs touch.
int expect_same_contacts(const PairRun& a, const PairRun& b, const std::string& what) {
  EXPECT_EQ(std::memcmp(&a.overlap, &b.overlap, sizeof(double)), 0) << what;
  int touching = 0;
  for (std::size_t p = 1; p < a.load.size(); ++p) {
    const PairLoad& x = a.load[p - 1];
    const PairLoad& y = b.load[p - 1];
    EXPECT_EQ(std::memcmp(x.force, y.force, sizeof x.force), 0) << what << ", pair " << p;
    EXPECT_EQ(std::memcmp(x.torque, y.torque, sizeof x.torque), 0) << what << ", pair " << p;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(
          std::memcmp(&a.pairs.pairs.spring[k][p], &b.pairs.pairs.spring[k][p], sizeof(double)), 0)
          << what << ", pair " << p << ", spring " << k;
    }
    touching += x.force[0] != 0.0 || x.force[2] != 0.0;
  }
  return touching;
}

constexpr std::size_t kPairs = 203;

TEST(PairKernel, FourAndEightLanesGiveBitwiseTheSameContacts) {
  // Both forms are compiled for every instruction set (core/dem/kernel_isa.h), so this runs the
  // CPU's best set's on any CPU, AVX-512's where the engine uses eight lanes.
  const PairRun four(&dem::pair_forces_four_lanes, kPairs);
  const PairRun eight(&dem::pair_forces_eight_lanes, kPairs);
  EXPECT_GT(four.overlap, 0.0);
  // Half the pairs are closer than d: the comparison covers contacts, not only zeros.
  EXPECT_GT(expect_same_contacts(four, eight, "eight lanes"), static_cast<int>(kPairs) / 4);
}

TEST(PairKernel, EveryInstructionSetGivesBitwiseTheSameContacts) {
  using dem::KernelIsa;
  const PairRun baseline(&dem::pair_forces_four_lanes<KernelIsa::kBaseline>, kPairs);
  const int compared = testing::for_each_kernel_isa([&](auto isa, const std::string& name) {
    constexpr KernelIsa set = decltype(isa)::value;
    if (set != KernelIsa::kBaseline) {  // the baseline's four lanes are the reference
      expect_same_contacts(baseline, PairRun(&dem::pair_forces_four_lanes<set>, kPairs),
                           name + ", four lanes");
    }
    expect_same_contacts(baseline, PairRun(&dem::pair_forces_eight_lanes<set>, kPairs),
                         name + ", eight lanes");
  });
  EXPECT_GE(compared, 1);
}

}  // namespace
}  // namespace siloflow
