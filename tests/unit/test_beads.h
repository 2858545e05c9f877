// Small set-ups shared by the engine tests.
#pragma once

#include <cmath>
#include <vector>

#include "worker/dem/simulation.h"

namespace siloflow::testing {

// A wide silo with nothing near the test beads but what the test puts there.
inline dem::SimulationConfig open_space_config() {
  dem::SimulationConfig c;
  c.silo.width_cm = 40.0;
  c.silo.orifice_radius_cm = 1.0;
  return c;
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
