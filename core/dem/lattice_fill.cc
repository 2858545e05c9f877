#include "core/dem/lattice_fill.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/dem/rng.h"

namespace siloflow::dem {
namespace {

// Calls site(x, z) for every lattice site in rows 0 .. max_rows-1 that lies inside the silo with
// room for a bead; stops when site returns false. The lattice is its own mirror image in x = 0
// (even rows have a site at x = 0, odd rows at ±a/2), and each row is visited from the centre
// outwards, left and right in turn, so that a partial top row is centred too. A fill started at
// one side wall sits off the mirror line and leaves its partial row to one side, and with it the
// fig6 point's flow came out lopsided the same way for every seed (docs/model.md, "Initial
// packing").
template <typename Site>
void for_each_site(const SimulationConfig& c, double spacing_over_d, int max_rows, Site site) {
  const double d = c.material.diameter_cm;
  const double a = spacing_over_d * d;
  const double half_room = 0.5 * c.silo.width_cm - 0.5 * a + 1e-12;
  const double r = c.silo.orifice_radius_cm;
  const double beta = c.silo.hopper_angle_deg * std::numbers::pi / 180.0;
  const double row_dz = a * std::sqrt(3.0) / 2.0;
  const auto inside = [&](double x, double z) {
    if (beta <= 0.0) return true;
    // The hopper wall from the orifice edge (±R, 0) up at angle β: a site's distance along it,
    // `along`, and off it, `above` (positive on the silo's side). A site beside the wall, the
    // orifice's own included (a steep wall leans over the edge's first rows: at β = 60° a site
    // just inside |x| = R is a/4 from it), needs half a spacing; one below the wall's start is as
    // far from the edge as from the lid, which the rows already keep.
    const double along = (std::fabs(x) - r) * std::cos(beta) + z * std::sin(beta);
    const double above = z * std::cos(beta) - (std::fabs(x) - r) * std::sin(beta);
    return !(along > 0.0 && above < 0.5 * a);
  };
  for (int row = 0; row < max_rows; ++row) {
    const double z = 0.5 * a + row * row_dz;
    const double shift = row % 2 ? 0.5 : 0.0;  // sites at x = ±(k + shift) a
    if (shift == 0.0 && inside(0.0, z) && !site(0.0, z)) return;
    for (int k = shift == 0.0 ? 1 : 0; (k + shift) * a <= half_room; ++k) {
      const double x = (k + shift) * a;
      if (inside(-x, z) && !site(-x, z)) return;
      if (inside(x, z) && !site(x, z)) return;
    }
  }
}

}  // namespace

std::int64_t beads_to_cover_orifice(const SimulationConfig& c, double spacing_over_d) {
  std::int64_t n = 0;
  for_each_site(c, spacing_over_d, 2, [&](double, double) { return ++n, true; });
  return n;
}

std::vector<BeadState> hexagonal_fill(const SimulationConfig& c, const FillSpec& fill) {
  if (fill.fill_height_cm <= 0.0 && fill.bead_count < 1) {
    throw std::invalid_argument("bead_count must be at least 1");
  }
  Rng rng(fill.seed);
  std::vector<BeadState> beads;
  const double gap = c.silo.gap_over_d * c.material.diameter_cm;
  // Generous row bound: the fill stops on the count or the height long before.
  const int max_rows = 1 << 20;
  for_each_site(c, fill.spacing_over_d, max_rows, [&](double x, double z) {
    if (fill.fill_height_cm > 0.0 ? z > fill.fill_height_cm
                                  : static_cast<std::int64_t>(beads.size()) >= fill.bead_count) {
      return false;
    }
    BeadState b;
    b.id = static_cast<std::int64_t>(beads.size());
    b.x = x;
    b.y = 0.5 * gap;
    b.z = z;
    // Direction uniform on the sphere: cos θ uniform in [−1, 1], φ uniform in [0, 2π).
    const double cos_t = rng.uniform(-1.0, 1.0);
    const double phi = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double sin_t = std::sqrt(1.0 - cos_t * cos_t);
    b.vx = fill.speed_cm_s * sin_t * std::cos(phi);
    b.vy = fill.speed_cm_s * sin_t * std::sin(phi);
    b.vz = fill.speed_cm_s * cos_t;
    beads.push_back(b);
    return true;
  });
  return beads;
}

}  // namespace siloflow::dem
