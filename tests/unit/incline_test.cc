// A bead on an inclined wall (a hopper wall at angle θ): it rolls without slipping with
// a = (5/7) g sin θ while tan θ < (7/2) μ, and slides with a = g (sin θ − μ cos θ) above.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/unit/test_beads.h"

namespace siloflow {
namespace {

// Acceleration along the slope, measured between 10 ms and 40 ms after release (the first
// milliseconds settle the contact and the tangential spring).
double slope_acceleration(double theta_deg, double mu) {
  auto config = testing::open_space_config();
  config.silo.hopper_angle_deg = theta_deg;
  config.material.friction = mu;
  const double th = theta_deg * std::numbers::pi / 180.0;
  const double r = 0.5 * config.material.diameter_cm;
  // Halfway up the right-hand hopper wall, resting on it: centre one radius along the normal.
  const double s = 8.0;  // cm from the orifice edge along the wall
  const double px = config.silo.orifice_radius_cm + s * std::cos(th), pz = s * std::sin(th);
  const double x = px - r * std::sin(th), z = pz + r * std::cos(th);
  dem::Simulation sim(config, {testing::bead_at(0, x, testing::mid_gap_cm(config), z)}, 1);
  auto along_slope_velocity = [&] {
    const auto b = sim.beads()[0];
    return -(b.vx * std::cos(th) + b.vz * std::sin(th));  // positive down the slope
  };
  const double dt = sim.time_step_s();
  sim.advance(std::llround(0.010 / dt));
  const double t1 = sim.time_s(), v1 = along_slope_velocity();
  sim.advance(std::llround(0.030 / dt));
  return (along_slope_velocity() - v1) / (sim.time_s() - t1);
}

TEST(Incline, RollsWithFiveSeventhsOfGSinTheta) {
  const double theta = 20.0, mu = 0.25;  // tan 20° = 0.36 < 3.5 μ = 0.875
  const double expected =
      5.0 / 7.0 * dem::kGravity_cm_s2 * std::sin(theta * std::numbers::pi / 180);
  EXPECT_NEAR(slope_acceleration(theta, mu), expected, 0.01 * expected);  // ± 1 %, docs/model.md
}

TEST(Incline, SlidesWithCoulombFrictionAboveTheRollingLimit) {
  const double theta = 60.0, mu = 0.25;  // tan 60° = 1.73 > 0.875
  const double th = theta * std::numbers::pi / 180;
  const double expected = dem::kGravity_cm_s2 * (std::sin(th) - mu * std::cos(th));
  EXPECT_NEAR(slope_acceleration(theta, mu), expected, 0.01 * expected);  // ± 1 %, docs/model.md
}

}  // namespace
}  // namespace siloflow
