// Step 1–2 of the run protocol: beads on a hexagonal lattice in the x–z plane at y = ε/2, filling
// the silo from the bottom, each with a speed of 10 cm/s in a random 3-D direction.
#pragma once

#include <cstdint>
#include <vector>

#include "core/dem/bead_state.h"
#include "core/dem/simulation_config.h"

namespace siloflow::dem {

struct FillSpec {
  std::int64_t bead_count = 120000;  // used when fill_height_cm is 0
  double fill_height_cm = 0.0;       // fill every lattice site up to this height instead
  double spacing_over_d = 1.01;      // nearest-neighbour distance of the lattice
  double speed_cm_s = 10.0;          // initial speed, direction uniform on the sphere
  std::uint64_t seed = 1;
};

// Lattice sites row by row from the bottom, each row from the centre outwards (left, then right);
// rows alternate with a half-spacing shift, and the lattice is mirror-symmetric in x = 0. Throws
// std::invalid_argument if the silo cannot hold the requested beads below its side walls.
std::vector<BeadState> hexagonal_fill(const SimulationConfig& config, const FillSpec& fill);

// Sites in the first two lattice rows: the fewest beads that cover the orifice.
std::int64_t beads_to_cover_orifice(const SimulationConfig& config, double spacing_over_d = 1.01);

}  // namespace siloflow::dem
