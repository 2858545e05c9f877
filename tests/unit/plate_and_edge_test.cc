// The front/back plates carry their own friction μ_w, and the orifice edges are touchable.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/test_beads.h"

namespace siloflow {
namespace {

// A 45° impact on the plate y = 0 (vx = 10, vy = −10 cm/s); returns the bead after the rebound.
dem::BeadState oblique_plate_impact(double plate_friction, double bead_friction) {
  auto config = testing::open_space_config();
  config.material.plate_friction = plate_friction;
  config.material.friction = bead_friction;
  config.numerics.time_step_s = dem::collision_time_s(config.material) / 200.0;
  dem::Simulation sim(config, {testing::bead_at(0, 0.0, 0.052, 10.0, 10.0, -10.0, 0.0)}, 1);
  const double r = 0.5 * config.material.diameter_cm;
  while (sim.beads()[0].y >= r) sim.advance(1);
  while (sim.beads()[0].y < r) sim.advance(1);
  return sim.beads()[0];
}

TEST(Plates, FrictionlessPlateLeavesTheTangentialVelocityAlone) {
  const auto b = oblique_plate_impact(0.0, 0.25);
  EXPECT_DOUBLE_EQ(b.vx, 10.0);
  EXPECT_DOUBLE_EQ(b.wz, 0.0);
  EXPECT_DOUBLE_EQ(b.wx, 0.0);
}

TEST(Plates, PlateFrictionSlowsTheBeadAndOnlyMuWSetsIt) {
  const auto slid = oblique_plate_impact(0.5, 0.25);
  const auto less = oblique_plate_impact(0.23, 0.25);
  // More plate friction, more tangential impulse: the bead leaves slower, and spinning. (The
  // tangential spring can reverse the contact point's slip, so vx may fall below the rigid-body
  // rolling value 5/7·10.)
  EXPECT_LT(slid.vx, less.vx);
  EXPECT_LT(less.vx, 9.0);
  EXPECT_NE(slid.wz, 0.0);
  // The bead–bead friction has nothing to do with the plate.
  const auto other_mu = oblique_plate_impact(0.5, 0.9);
  EXPECT_EQ(slid.vx, other_mu.vx);
  EXPECT_EQ(slid.wz, other_mu.wz);
}

TEST(Plates, ObliqueImpactMatchesLammps) {
  // peers/RESULTS.md: the same 45° impact on the plate with μ_w = 0.23 gives vx' = 5.5654 cm/s in
  // LAMMPS (whose Coulomb test includes the dashpot, as ours). The integrators differ slightly
  // (our dashpots see predicted velocities), so agreement is asked to 1 %.
  const auto b = oblique_plate_impact(0.23, 0.25);
  EXPECT_NEAR(b.vx, 5.5654, 0.01 * 5.5654);
}

TEST(OrificeEdge, BeadBridgingANarrowOrificeRestsOnItsEdges) {
  // An orifice narrower than a bead (R = 0.4 d): a bead centred over it touches only the two
  // edge points and must rest there, at z = sqrt((d/2)² − R²), instead of falling through.
  auto config = testing::open_space_config();
  config.silo.width_cm = 2.0;
  config.silo.orifice_radius_cm = 0.04;
  const double r = 0.5 * config.material.diameter_cm;
  const double z_rest = std::sqrt(r * r - 0.04 * 0.04);
  dem::Simulation sim(config,
                      {testing::bead_at(0, 0.0, testing::mid_gap_cm(config), z_rest + 1e-4)}, 1);
  sim.set_orifice_open(true);
  sim.advance(std::llround(0.05 / sim.time_step_s()));
  const auto b = sim.beads()[0];
  EXPECT_NEAR(b.z, z_rest, 1e-5);  // the static overlap m g / k_n is ~1e-8 cm
  EXPECT_NEAR(b.x, 0.0, 1e-9);
  // The floor's two edges carry the bead's weight (± 1 %).
  const double weight = sim.constants().mass_g * dem::kGravity_cm_s2;
  EXPECT_NEAR(sim.wall_force_dyn(dem::WallKind::kFloor)[2], -weight, 0.01 * weight);
}

TEST(OrificeEdge, BeadBesideTheOrificeIsPushedOffTheEdge) {
  // A bead whose centre is just inside the orifice, touching the right edge: the edge pushes it
  // towards the centre as it falls through.
  auto config = testing::open_space_config();
  const double r = 0.5 * config.material.diameter_cm;
  const double x = config.silo.orifice_radius_cm - 0.3 * r;
  const double z = std::sqrt(r * r - 0.09 * r * r) - 1e-5;
  dem::Simulation sim(config, {testing::bead_at(0, x, testing::mid_gap_cm(config), z)}, 1);
  sim.set_orifice_open(true);
  sim.advance(20000);  // 40 ms: it falls about 0.8 cm
  const auto b = sim.beads()[0];
  EXPECT_LT(b.vx, -0.1);
  EXPECT_LT(b.z, 0.0);  // and it went through
}

}  // namespace
}  // namespace siloflow
