// One bead as the outside world sees it (positions in cm, velocities in cm/s, spins in rad/s).
#pragma once

#include <cstdint>

namespace siloflow::dem {

struct BeadState {
  std::int64_t id = 0;
  double x = 0, y = 0, z = 0;
  double vx = 0, vy = 0, vz = 0;
  double wx = 0, wy = 0, wz = 0;
};

// A bead's centre crossing the exit line z = 0 downward, interpolated within the step.
struct ExitCrossing {
  double time_s;  // simulation time of the crossing
  std::int64_t bead_id;
  double x_cm;
  double vx_cm_s;
  double vz_cm_s;
};

}  // namespace siloflow::dem
