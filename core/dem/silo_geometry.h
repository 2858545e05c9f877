// The silo or hopper: walls as segments in the x–z plane, extruded along y between the plates.
#pragma once

#include <cstdint>
#include <vector>

namespace siloflow::dem {

// What a user sets. Coordinates: x across the width (centre 0), z up, exit line z = 0.
struct SiloGeometry {
  double width_cm = 40.0;          // W: side walls at x = ±W/2
  double orifice_radius_cm = 1.0;  // R: the orifice is |x| < R at z = 0
  double hopper_angle_deg = 0.0;   // β from the horizontal; 0 is a flat-bottomed silo
  double gap_over_d = 1.10;        // ε / d: plates at y = 0 and y = ε
};

enum class WallKind : std::uint8_t { kFloor, kHopper, kSide, kLid };
inline constexpr int kWallKindCount = 4;

// A segment from a to b. An end that is a free edge (an orifice edge) can be touched by a bead;
// an end joined to another segment is not, so a bead sitting over a joint feels one wall, not two.
struct WallSegment {
  double ax_cm, az_cm, bx_cm, bz_cm;
  bool a_is_edge;
  bool b_is_edge;
  WallKind kind;
};

// The side walls reach up to `top_cm`. With the orifice closed a lid spans |x| < R (for β = 0 the
// floor is one segment, so the closed floor has no joints under the beads).
std::vector<WallSegment> build_walls(const SiloGeometry& silo, bool orifice_open, double top_cm);

// Height of the hopper walls where they meet the side walls: (W/2 − R) tan β.
double hopper_height_cm(const SiloGeometry& silo);

}  // namespace siloflow::dem
