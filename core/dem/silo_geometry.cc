#include "core/dem/silo_geometry.h"

#include <cmath>
#include <numbers>

namespace siloflow::dem {

double hopper_height_cm(const SiloGeometry& silo) {
  if (silo.hopper_angle_deg <= 0.0) return 0.0;
  const double beta = silo.hopper_angle_deg * std::numbers::pi / 180.0;
  return (0.5 * silo.width_cm - silo.orifice_radius_cm) * std::tan(beta);
}

std::vector<WallSegment> build_walls(const SiloGeometry& silo, bool orifice_open, double top_cm) {
  const double half_w = 0.5 * silo.width_cm;
  const double r = silo.orifice_radius_cm;
  const double h = hopper_height_cm(silo);
  std::vector<WallSegment> walls;
  walls.push_back({-half_w, h, -half_w, top_cm, false, true, WallKind::kSide});
  walls.push_back({half_w, h, half_w, top_cm, false, true, WallKind::kSide});
  const WallKind bottom = h > 0.0 ? WallKind::kHopper : WallKind::kFloor;
  if (!orifice_open && h == 0.0) {
    walls.push_back({-half_w, 0.0, half_w, 0.0, false, false, WallKind::kFloor});
    return walls;
  }
  // Each bottom wall runs from its orifice edge (a) outwards to the side wall (b).
  walls.push_back({-r, 0.0, -half_w, h, orifice_open, false, bottom});
  walls.push_back({r, 0.0, half_w, h, orifice_open, false, bottom});
  if (!orifice_open) walls.push_back({-r, 0.0, r, 0.0, false, false, WallKind::kLid});
  return walls;
}

}  // namespace siloflow::dem
