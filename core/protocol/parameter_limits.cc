#include "core/protocol/parameter_limits.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace siloflow::protocol {
namespace {

using S = DischargeSpec;

}  // namespace

bool in_range(const ParameterLimit& l, double v) {
  if (l.zero_means_default && v == 0.0) return true;
  return (l.lo_open ? v > l.lo : v >= l.lo) && (l.hi_open ? v < l.hi : v <= l.hi);
}

const std::vector<ParameterLimit>& parameter_limits() {
  // clang-format off
  static const std::vector<ParameterLimit> limits = {
    // The silo. A 10 m silo of 1 µm beads would not fit the bead limit anyway.
    {"width_cm", 0.0, 1000.0, true, false, "cm", [](const S& s) { return s.simulation.silo.width_cm; }},
    {"orifice_radius_cm", 0.0, 500.0, true, false, "cm", [](const S& s) { return s.simulation.silo.orifice_radius_cm; }},
    {"hopper_angle_deg", 0.0, 85.0, false, false, "deg", [](const S& s) { return s.simulation.silo.hopper_angle_deg; }},
    {"gap_over_d", 1.0, 2.0, false, true, "d", [](const S& s) { return s.simulation.silo.gap_over_d; }, false, "one layer: d <= gap < 2d"},
    {"plate_friction", 0.0, 10.0, false, false, "", [](const S& s) { return s.simulation.material.plate_friction; }},
    // The beads: from a 1 µm powder grain to a 10 cm ball; densities of foams to osmium's.
    {"diameter_cm", 1e-4, 10.0, false, false, "cm", [](const S& s) { return s.simulation.material.diameter_cm; }},
    {"density_g_cm3", 0.01, 100.0, false, false, "g/cm^3", [](const S& s) { return s.simulation.material.density_g_cm3; }},
    {"normal_stiffness_g_s2", 1.0, 1e12, false, false, "g/s^2", [](const S& s) { return s.simulation.material.normal_stiffness_g_s2; }},
    {"restitution", 0.0, 1.0, true, false, "", [](const S& s) { return s.simulation.material.restitution; }},
    {"friction", 0.0, 10.0, false, false, "", [](const S& s) { return s.simulation.material.friction; }},
    {"tangential_stiffness_ratio", 0.0, 10.0, true, false, "", [](const S& s) { return s.simulation.material.tangential_stiffness_ratio; }},
    {"damping_ratio", 0.0, 1000.0, true, false, "", [](const S& s) { return s.simulation.material.damping_ratio; }},
    // The fill.
    // The count is not read when a fill height decides the beads.
    {"bead_count", 1.0, double(kMaxBeads), false, false, "", [](const S& s) { return s.fill.fill_height_cm != 0.0 ? 1.0 : double(s.fill.bead_count); }},
    {"fill_height_cm", 0.0, 1000.0, true, false, "cm", [](const S& s) { return s.fill.fill_height_cm; }, true},
    // Numerics. dt has its upper bound from t_c (validate); here only finite and positive, and
    // no smaller than 1 ns, below which a run could never end.
    {"time_step_s", 1e-9, 1.0, false, false, "s", [](const S& s) { return s.simulation.numerics.time_step_s; }, true},
    {"skin_over_d", 0.0, 1.0, true, false, "d", [](const S& s) { return s.simulation.numerics.skin_over_d; }},
    {"max_overlap_over_d", 0.0, 0.5, true, false, "d", [](const S& s) { return s.simulation.numerics.max_overlap_over_d; }},
    {"removal_depth_over_d", 1.0, 1000.0, false, false, "d", [](const S& s) { return s.simulation.numerics.removal_depth_over_d; }},
    // The protocol. A settling threshold below 1e-15 erg (a 4 mg bead at 10 nm/s) is never met.
    {"settle_energy_per_bead_erg", 1e-15, 1.0, false, false, "erg", [](const S& s) { return s.settle.kinetic_energy_per_bead_erg; }},
    {"settle_max_time_s", 0.0, 100.0, false, false, "s", [](const S& s) { return s.settle.max_time_s; }},
    // As slow as the energy's floor; a bead at 10 m/s is flying, not settling.
    {"settle_max_bead_speed_cm_s", 1e-6, 1000.0, false, false, "cm/s", [](const S& s) { return s.settle.max_bead_speed_cm_s; }, true},
    {"max_discharge_time_s", 0.0, 1000.0, true, false, "s", [](const S& s) { return s.limits.max_time_s; }},
    {"clog_time_s", 0.0, 100.0, true, false, "s", [](const S& s) { return s.limits.clog_time_s; }},
    // The probes.
    {"beads_per_block", 1.0, 100000.0, false, false, "", [](const S& s) { return double(s.flow.beads_per_block); }},
    {"skip_blocks", 0.0, 10000.0, false, false, "", [](const S& s) { return double(s.flow.skip_blocks); }},
    {"blocks", 1.0, 100000.0, false, false, "", [](const S& s) { return double(s.flow.blocks); }},
    {"profile_bins", 1.0, 1000.0, false, false, "", [](const S& s) { return double(s.profiles.velocity_bins); }},
    {"frame_interval_s", 1e-6, 1.0, false, false, "s", [](const S& s) { return s.profiles.frame_interval_s; }},
    {"snapshot_every_s", 0.0, 1000.0, false, false, "s", [](const S& s) { return s.snapshots.every_s; }},
  };
  // clang-format on
  return limits;
}

const ParameterLimit& parameter_limit(std::string_view field) {
  for (const auto& l : parameter_limits()) {
    if (field == l.field) return l;
  }
  throw std::out_of_range("no limit for the parameter " + std::string(field));
}

std::string range_text(const ParameterLimit& l) {
  std::string out = std::string(l.lo_open ? "(" : "[") + dem::format_number(l.lo) + ", " +
                    dem::format_number(l.hi) + (l.hi_open ? ")" : "]");
  if (*l.unit) out += std::string(" ") + l.unit;
  return out;
}

std::int64_t bead_count_bound(const DischargeSpec& spec) {
  if (spec.fill.fill_height_cm <= 0.0) return spec.fill.bead_count;
  const double pitch = spec.fill.spacing_over_d * spec.simulation.material.diameter_cm;
  const double per_row = std::ceil(spec.simulation.silo.width_cm / pitch) + 1.0;
  const double rows = std::ceil(spec.fill.fill_height_cm / (pitch * std::sqrt(3.0) / 2.0)) + 1.0;
  return static_cast<std::int64_t>(std::min(per_row * rows, 9e18));
}

std::vector<dem::ParameterError> check_limits(const DischargeSpec& spec) {
  std::vector<dem::ParameterError> errors;
  for (const auto& l : parameter_limits()) {
    const double v = l.value(spec);
    if (in_range(l, v)) continue;
    errors.push_back({l.field, range_text(l) + (*l.why ? std::string(" (") + l.why + ")" : ""), v});
  }
  if (errors.empty() && bead_count_bound(spec) > kMaxBeads) {
    errors.push_back({"fill_height_cm",
                      "a height that holds at most " + std::to_string(kMaxBeads) + " beads",
                      spec.fill.fill_height_cm});
  }
  return errors;
}

}  // namespace siloflow::protocol
