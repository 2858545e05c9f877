// A resting packing: its kinetic energy decays, no bead drifts, and its weight rests on the walls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/dem/lattice_fill.h"
#include "core/dem/simulation.h"

namespace siloflow {
namespace {

struct Settled {
  double kinetic_energy_per_bead_erg;
  double max_drift_cm;
  double weight_dyn;
  double floor_dyn, side_dyn, plates_dyn;  // upward support, averaged over 2000 steps
};

Settled settle(double friction, double plate_friction) {
  dem::SimulationConfig config;
  config.silo.width_cm = 2.0;
  config.silo.orifice_radius_cm = 0.3;
  config.material.friction = friction;
  config.material.plate_friction = plate_friction;
  dem::FillSpec fill;
  fill.bead_count = 300;
  fill.seed = 3;
  dem::Simulation sim(config, dem::hexagonal_fill(config, fill), 2);
  sim.advance(std::llround(0.4 / sim.time_step_s()));
  Settled s{};
  s.kinetic_energy_per_bead_erg = sim.kinetic_energy_erg() / 300.0;
  const auto before = sim.beads();
  const int steps = 2000;
  for (int i = 0; i < steps; ++i) {
    sim.advance(1);
    s.floor_dyn -= sim.wall_force_dyn(dem::WallKind::kFloor)[2] / steps;
    s.side_dyn -= sim.wall_force_dyn(dem::WallKind::kSide)[2] / steps;
    s.plates_dyn -= sim.plate_force_dyn()[2] / steps;
  }
  const auto after = sim.beads();
  for (std::size_t i = 0; i < after.size(); ++i) {
    s.max_drift_cm =
        std::max(s.max_drift_cm, std::hypot(after[i].x - before[i].x, after[i].z - before[i].z));
  }
  s.weight_dyn = 300.0 * sim.constants().mass_g * dem::kGravity_cm_s2;
  return s;
}

TEST(RestingPacking, LosesItsEnergyAndTheWallsCarryItsWeight) {
  const Settled s = settle(0.25, 0.23);
  // From 0.2 erg per bead (10 cm/s) to a bed at rest: below 1e-7 erg, a speed under 0.01 cm/s.
  EXPECT_LT(s.kinetic_energy_per_bead_erg, 1e-7);
  // No bead moves more than a thousandth of a diameter in 4 ms.
  EXPECT_LT(s.max_drift_cm, 1e-4);
  // At rest the net force on the beads vanishes: floor, side walls and (by friction) the plates
  // hold the weight together, ± 1 %. With friction the walls take part of it (Janssen).
  EXPECT_NEAR(s.floor_dyn + s.side_dyn + s.plates_dyn, s.weight_dyn, 0.01 * s.weight_dyn);
  EXPECT_GT(s.floor_dyn, 0.3 * s.weight_dyn);
}

TEST(RestingPacking, WithoutFrictionTheFloorAloneCarriesTheWeight) {
  const Settled s = settle(0.0, 0.0);
  // Frictionless vertical walls and plates can push only sideways: the floor carries it all.
  EXPECT_NEAR(s.floor_dyn, s.weight_dyn, 0.01 * s.weight_dyn);
  EXPECT_NEAR(s.side_dyn, 0.0, 1e-9 * s.weight_dyn);
  EXPECT_NEAR(s.plates_dyn, 0.0, 1e-9 * s.weight_dyn);
}

}  // namespace
}  // namespace siloflow
