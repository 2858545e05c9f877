// Step 3 of the protocol (docs/model.md): settling ends when the bed is at rest by the spec's
// criteria, the mean kinetic energy per bead and, when given, the fastest bead's speed.
#include <gtest/gtest.h>

#include "core/protocol/discharge.h"

namespace siloflow {
namespace {

// 300 beads in a 2 cm silo: a bed that comes to rest in a few tenths of a second. The discharge
// after the opening is cut at 2 ms; only the settling is looked at.
protocol::DischargeSpec small_bed() {
  protocol::DischargeSpec spec;
  spec.simulation.silo.width_cm = 2.0;
  spec.simulation.silo.orifice_radius_cm = 0.3;
  spec.simulation.seed = spec.fill.seed = 3;
  spec.fill.bead_count = 300;
  spec.limits.max_time_s = 0.002;
  return spec;
}

TEST(Settling, AGivenBeadSpeedHoldsItUntilTheFastestBeadIsThatSlow) {
  const auto by_energy = protocol::run_discharge(small_bed(), 1);
  ASSERT_EQ(by_energy.settle_end, protocol::SettleEnd::kEnergyThreshold);
  EXPECT_LT(by_energy.settle_kinetic_energy_per_bead_erg, 1e-7);
  // The mean is below 1e-7 erg (0.007 cm/s for these 4 mg beads), but the fastest bead is faster
  // than the mean: the speed criterion below is not met at the same check.
  const double speed = by_energy.settle_max_bead_speed_cm_s / 4;
  ASSERT_GT(speed, 0.0);

  protocol::DischargeSpec spec = small_bed();
  spec.settle.max_bead_speed_cm_s = speed;
  const auto by_speed = protocol::run_discharge(spec, 1);
  ASSERT_EQ(by_speed.settle_end, protocol::SettleEnd::kEnergyThreshold);
  // Checked every 5 ms: it ends at least one check later, with every bead slower than asked.
  EXPECT_GE(by_speed.settle_time_s, by_energy.settle_time_s + 0.005 - 1e-9);
  EXPECT_LT(by_speed.settle_max_bead_speed_cm_s, speed);
  EXPECT_LT(by_speed.settle_kinetic_energy_per_bead_erg, 1e-7);
  RecordProperty("settle_s", std::to_string(by_energy.settle_time_s) + " -> " +
                                 std::to_string(by_speed.settle_time_s));
  RecordProperty("max_speed_cm_s", std::to_string(by_energy.settle_max_bead_speed_cm_s) + " -> " +
                                       std::to_string(by_speed.settle_max_bead_speed_cm_s));
}

}  // namespace
}  // namespace siloflow
