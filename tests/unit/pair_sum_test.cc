// The second half-kick's pair sums (core/dem/force_kernels.h): each bead adds the loads its
// incidence row names, the force negated where it is the pair's partner and the torque as it is
// (equal spheres), in the row's order. Five beads: one block of four lanes and the scalar tail;
// every instruction set's kernel the CPU runs.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "core/dem/force_kernels.h"
#include "core/dem/kernel_isa.h"
#include "core/dem/material.h"
#include "tests/unit/kernel_isas.h"

namespace siloflow {
namespace {

using dem::IncidenceTable;
using dem::PairLoad;

struct KickCase {
  static constexpr std::size_t kBeads = 5;
  static constexpr double kGapCm = 0.11;
  std::array<std::vector<double>, 17> arrays;  // v, ω, f, t, plate springs, x0, z0
  std::vector<std::uint8_t> crossed = std::vector<std::uint8_t>(kBeads, 0);
  std::vector<dem::MotionState> motion;
  dem::PairArrays pairs;
  IncidenceTable incidences;

  KickCase() {
    for (auto& a : arrays) a.assign(kBeads, 0.0);
    // At rest, mid-gap, apart: no plate touched, so a bead's load is its pairs' alone.
    for (std::size_t i = 0; i < kBeads; ++i) {
      motion.push_back({0.3 * static_cast<double>(i), kGapCm / 2, 1.0, 0, 0, 0, 0, 0, 0});
    }
    // Slot 0 and 1 hold two pairs' loads; slot 2, the last, stays zero for the padding.
    pairs.load.assign(3, PairLoad{});
    pairs.load[0] = {{1, 2, 3, 0}, {4, 5, 6, 0}};
    pairs.load[1] = {{10, 20, 30, 0}, {40, 50, 60, 0}};
    incidences.width = 3;
    const std::uint32_t zero = IncidenceTable::owned(2);
    incidences.entry.assign(kBeads * incidences.width, zero);
    // Bead 1 (a lane of the block) and bead 4 (the scalar tail): owner of slot 0, partner of
    // slot 1; bead 2: partner of slot 0 only.
    for (const std::size_t i : {std::size_t{1}, std::size_t{4}}) {
      incidences.entry[i * 3 + 0] = IncidenceTable::owned(0);
      incidences.entry[i * 3 + 1] = IncidenceTable::partnered(1);
    }
    incidences.entry[2 * 3 + 0] = IncidenceTable::partnered(0);
  }

  dem::BeadArrays beads() {
    auto a = [&](int k) { return arrays[static_cast<std::size_t>(k)].data(); };
    return {a(0),  a(1),  a(2),  a(3),  a(4),  a(5),  a(6),  a(7),           a(8),         a(9),
            a(10), a(11), a(12), a(13), a(14), a(15), a(16), crossed.data(), motion.data()};
  }
  double fx(std::size_t i) const { return arrays[6][i]; }
  double fy(std::size_t i) const { return arrays[7][i]; }
  double fz(std::size_t i) const { return arrays[8][i]; }
  double tx(std::size_t i) const { return arrays[9][i]; }
  double ty(std::size_t i) const { return arrays[10][i]; }
  double tz(std::size_t i) const { return arrays[11][i]; }
};

using Kick = dem::DriftOutcome (*)(const dem::ContactConstants&, double, const dem::Domain&,
                                   const dem::BeadArrays&, const dem::PairArrays&,
                                   const IncidenceTable&, const dem::KickExtras&, std::size_t,
                                   std::size_t, const dem::Watch&);

void expect_pair_sums(Kick kick) {
  KickCase k;
  const dem::ContactConstants c = dem::derive_contact_constants(dem::BeadMaterial{});
  const dem::Domain domain{10.0, KickCase::kGapCm, 10.0, 0.0, 0.0};
  const dem::KickExtras extras{nullptr, nullptr, 0, 0.0};  // no walls, no weight
  kick(c, 1e-6, domain, k.beads(), k.pairs, k.incidences, extras, 0, KickCase::kBeads,
       dem::Watch{nullptr, 0, nullptr});
  // Small integers: every sum is exact, so equality is the test.
  for (const std::size_t i : {std::size_t{1}, std::size_t{4}}) {
    SCOPED_TRACE(i);
    EXPECT_EQ(k.fx(i), 1.0 - 10.0);
    EXPECT_EQ(k.fy(i), 2.0 - 20.0);
    EXPECT_EQ(k.fz(i), 3.0 - 30.0);
    EXPECT_EQ(k.tx(i), 4.0 + 40.0);
    EXPECT_EQ(k.ty(i), 5.0 + 50.0);
    EXPECT_EQ(k.tz(i), 6.0 + 60.0);
  }
  EXPECT_EQ(k.fx(2), -1.0);
  EXPECT_EQ(k.fz(2), -3.0);
  EXPECT_EQ(k.tz(2), 6.0);
  for (const std::size_t i : {std::size_t{0}, std::size_t{3}}) {
    SCOPED_TRACE(i);
    EXPECT_EQ(k.fx(i), 0.0);
    EXPECT_EQ(k.ty(i), 0.0);
  }
}

TEST(PairSum, PartnersTakeTheForceNegatedAndTheTorqueAsItIs) {
  const int ran = testing::for_each_kernel_isa([](auto isa, const char* name) {
    SCOPED_TRACE(name);
    expect_pair_sums(&dem::second_half_kick<decltype(isa)::value>);
  });
  EXPECT_GE(ran, 1);
}

}  // namespace
}  // namespace siloflow
