#include "core/dem/simulation_config.h"

#include <cmath>
#include <sstream>

namespace siloflow::dem {
std::string format_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

namespace {

class Checker {
 public:
  // Requires lo < v < hi (open_lo / open_hi) or lo <= v <= hi; NaN always fails.
  void range(const std::string& field, double v, double lo, bool open_lo, double hi, bool open_hi,
             const std::string& unit, const std::string& why = "") {
    const bool ok_lo = open_lo ? v > lo : v >= lo;
    const bool ok_hi = open_hi ? v < hi : v <= hi;
    if (ok_lo && ok_hi) return;
    std::string allowed = std::string(open_lo ? "(" : "[") + format_number(lo) + ", " +
                          (std::isinf(hi) ? "inf" : format_number(hi)) + (open_hi ? ")" : "]");
    if (!unit.empty()) allowed += " " + unit;
    if (!why.empty()) allowed += " (" + why + ")";
    errors.push_back({field, allowed, v});
  }
  std::vector<ParameterError> errors;
};

constexpr double kInf = INFINITY;

}  // namespace

double resolved_time_step_s(const SimulationConfig& c) {
  return c.numerics.time_step_s > 0.0 ? c.numerics.time_step_s
                                      : collision_time_s(c.material) / 50.0;
}

std::string ParameterError::message() const {
  return field + " must be in " + allowed + ", got " + format_number(given);
}

std::vector<ParameterError> validate(const SimulationConfig& c) {
  Checker k;
  const BeadMaterial& m = c.material;
  k.range("diameter_cm", m.diameter_cm, 0.0, true, kInf, true, "cm");
  k.range("density_g_cm3", m.density_g_cm3, 0.0, true, kInf, true, "g/cm^3");
  k.range("normal_stiffness_g_s2", m.normal_stiffness_g_s2, 0.0, true, kInf, true, "g/s^2");
  k.range("restitution", m.restitution, 0.0, true, 1.0, false, "");
  k.range("friction", m.friction, 0.0, false, kInf, true, "");
  k.range("plate_friction", m.plate_friction, 0.0, false, kInf, true, "");
  k.range("tangential_stiffness_ratio", m.tangential_stiffness_ratio, 0.0, true, kInf, true, "");
  k.range("damping_ratio", m.damping_ratio, 0.0, true, kInf, true, "");
  const SiloGeometry& s = c.silo;
  k.range("width_cm", s.width_cm, 4.0 * m.diameter_cm, false, kInf, true, "cm",
          "room for beads beside the orifice: W >= 4d");
  if (k.errors.empty() || std::isfinite(s.width_cm)) {
    k.range("orifice_radius_cm", s.orifice_radius_cm, 0.0, true, 0.5 * s.width_cm, true, "cm",
            "0 < R < W/2");
  }
  k.range("hopper_angle_deg", s.hopper_angle_deg, 0.0, false, 90.0, true, "deg");
  k.range("gap_over_d", s.gap_over_d, 1.0, false, 2.0, true, "d", "one layer: d <= gap < 2d");
  const Numerics& n = c.numerics;
  if (m.diameter_cm > 0 && m.density_g_cm3 > 0 && m.normal_stiffness_g_s2 > 0 &&
      m.restitution > 0 && m.restitution <= 1.0) {
    const double tc = collision_time_s(m);
    k.range("time_step_s", resolved_time_step_s(c), 0.0, true, tc / 10.0, false, "s",
            "dt <= t_c/10, t_c = " + format_number(tc) + " s");
  }
  k.range("skin_over_d", n.skin_over_d, 0.0, true, 1.0, false, "d");
  k.range("max_overlap_over_d", n.max_overlap_over_d, 0.0, true, 0.5, false, "d");
  k.range("removal_depth_over_d", n.removal_depth_over_d, 1.0, false, kInf, true, "d");
  return k.errors;
}

}  // namespace siloflow::dem
