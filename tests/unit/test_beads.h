// Small set-ups shared by the engine tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/dem/simulation.h"

namespace siloflow::testing {

// A wide silo with nothing near the test beads but what the test puts there.
inline dem::SimulationConfig open_space_config() {
  dem::SimulationConfig c;
  c.silo.width_cm = 40.0;
  c.silo.orifice_radius_cm = 1.0;
  return c;
}

// A small flowing hopper (β = 30°, W = 3 cm, R = 0.4 cm) whose beads are reinjected soon after
// they leave (3 d below the exit), so that a few thousand steps exercise crossings, removals and
// reinjections.
inline dem::SimulationConfig small_reinjecting_hopper(std::uint64_t seed) {
  dem::SimulationConfig config;
  config.silo.width_cm = 3.0;
  config.silo.orifice_radius_cm = 0.4;
  config.silo.hopper_angle_deg = 30.0;
  config.numerics.reinject = true;
  config.numerics.removal_depth_over_d = 3.0;
  config.seed = seed;
  return config;
}

inline dem::BeadState bead_at(std::int64_t id, double x, double y, double z, double vx = 0,
                              double vy = 0, double vz = 0) {
  dem::BeadState b;
  b.id = id;
  b.x = x, b.y = y, b.z = z;
  b.vx = vx, b.vy = vy, b.vz = vz;
  return b;
}

inline double mid_gap_cm(const dem::SimulationConfig& c) {
  return 0.5 * c.silo.gap_over_d * c.material.diameter_cm;
}

}  // namespace siloflow::testing
