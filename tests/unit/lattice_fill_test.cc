// The initial lattice (core/dem/lattice_fill.cc): no bead may start inside a wall. A bead that
// starts overlapping one is thrown off at the first step, or, past the engine's overlap bound,
// ends the run at step 1 (a 4.5 cm hopper at 60° with R = 0.6 cm did).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "core/dem/lattice_fill.h"
#include "core/dem/silo_geometry.h"

namespace siloflow {
namespace {

double distance_to_segment(double x, double z, const dem::WallSegment& w) {
  const double ux = w.bx_cm - w.ax_cm, uz = w.bz_cm - w.az_cm;
  const double t =
      std::clamp(((x - w.ax_cm) * ux + (z - w.az_cm) * uz) / (ux * ux + uz * uz), 0.0, 1.0);
  return std::hypot(x - (w.ax_cm + t * ux), z - (w.az_cm + t * uz));
}

TEST(LatticeFill, NoBeadStartsInsideAWallOfASteepOrNarrowHopper) {
  for (const double beta : {0.0, 30.0, 45.0, 60.0, 75.0}) {
    for (const auto& [width, radius] : {std::pair{4.5, 0.6}, {5.0, 0.9}, {6.0, 1.2}, {10.0, 1.0}}) {
      dem::SimulationConfig config;
      config.silo.width_cm = width;
      config.silo.orifice_radius_cm = radius;
      config.silo.hopper_angle_deg = beta;
      dem::FillSpec fill;
      fill.bead_count = 2000;
      const auto beads = dem::hexagonal_fill(config, fill);
      ASSERT_FALSE(beads.empty());
      const double top = beads.back().z + 1.0;
      const double d = config.material.diameter_cm;
      double closest = 1e9;
      for (const auto& wall : dem::build_walls(config.silo, false, top)) {
        for (const auto& b : beads)
          closest = std::min(closest, distance_to_segment(b.x, b.z, wall));
      }
      // A radius from every wall: the lattice's spacing is at least d, so a bead touches a wall
      // at most (1e-9 cm for the rounding of the rows' positions).
      EXPECT_GE(closest, 0.5 * d - 1e-9)
          << "β = " << beta << "°, W = " << width << " cm, R = " << radius << " cm";
    }
  }
}

// The lattice is its own mirror image in x = 0 and a partial top row is centred, so that nothing
// in the initial packing favours one side: of 2001 beads (an odd count, so the last row is
// partial and one bead has no mirror) every bead but at most one has its mirror image, exactly.
TEST(LatticeFill, IsMirrorSymmetricAndCentresAPartialTopRow) {
  for (const double beta : {0.0, 30.0, 60.0}) {
    dem::SimulationConfig config;
    config.silo.width_cm = 10.0;
    config.silo.hopper_angle_deg = beta;
    dem::FillSpec fill;
    fill.bead_count = 2001;
    const auto beads = dem::hexagonal_fill(config, fill);
    ASSERT_EQ(beads.size(), 2001u);
    std::set<std::pair<double, double>> sites;
    for (const auto& b : beads) sites.insert({b.x, b.z});
    int unpaired = 0;
    for (const auto& b : beads) unpaired += sites.count({-b.x, b.z}) ? 0 : 1;
    EXPECT_LE(unpaired, 1) << "β = " << beta << "°";
    const double top = beads.back().z;
    double lowest = 0, highest = 0;  // the top row's extent
    for (const auto& b : beads) {
      if (b.z != top) continue;
      lowest = std::min(lowest, b.x), highest = std::max(highest, b.x);
    }
    // Filled from the centre outwards: its two ends are a spacing apart at most.
    EXPECT_LE(std::abs(highest + lowest), 1.01 * config.material.diameter_cm + 1e-12)
        << "β = " << beta << "°";
  }
}

}  // namespace
}  // namespace siloflow
