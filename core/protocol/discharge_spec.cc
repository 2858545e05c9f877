#include "core/protocol/discharge_spec.h"

#include <cmath>
#include <sstream>
#include <string>

#include "core/protocol/parameter_limits.h"

namespace siloflow::protocol {
namespace {

void require_positive(std::vector<dem::ParameterError>& errors, const std::string& field, double v,
                      const std::string& unit) {
  if (!(v > 0.0) || !std::isfinite(v)) errors.push_back({field, "(0, inf) " + unit, v});
}

}  // namespace

std::vector<dem::ParameterError> validate(const DischargeSpec& spec) {
  // Every parameter in its finite range first: the rules below relate parameters and may loop
  // over the silo (beads_to_cover_orifice), which only a bounded spec keeps short.
  if (auto errors = check_limits(spec); !errors.empty()) return errors;
  auto errors = dem::validate(spec.simulation);
  // The engine takes any orifice (a narrow one is a test of its edges); a run through one that no
  // bead fits through measures nothing.
  const double d = spec.simulation.material.diameter_cm;
  if (errors.empty() && spec.simulation.silo.orifice_radius_cm < 0.5 * d) {
    errors.push_back({"orifice_radius_cm",
                      "[" + dem::format_number(0.5 * d) +
                          ", W/2) cm (an orifice narrower than a "
                          "bead passes none)",
                      spec.simulation.silo.orifice_radius_cm});
  }
  const auto& fill = spec.fill;
  if (fill.fill_height_cm != 0.0) {
    if (fill.fill_height_cm < 2.0 * d) {
      errors.push_back({"fill_height_cm",
                        "[" + std::to_string(2.0 * d) +
                            ", inf) cm "
                            "(at least two rows of beads over the orifice)",
                        fill.fill_height_cm});
    }
  } else if (errors.empty()) {
    const auto need = dem::beads_to_cover_orifice(spec.simulation, fill.spacing_over_d);
    if (fill.bead_count < need) {
      errors.push_back({"bead_count",
                        "[" + std::to_string(need) + ", inf) (two full rows cover the orifice)",
                        static_cast<double>(fill.bead_count)});
    }
  }
  if (!(fill.spacing_over_d >= 1.0 && fill.spacing_over_d < 2.0)) {
    errors.push_back({"fill_spacing_over_d", "[1, 2) d", fill.spacing_over_d});
  }
  if (!(fill.speed_cm_s >= 0.0) || !std::isfinite(fill.speed_cm_s)) {
    errors.push_back({"fill_speed_cm_s", "[0, inf) cm/s", fill.speed_cm_s});
  }
  require_positive(errors, "settle_energy_per_bead_erg", spec.settle.kinetic_energy_per_bead_erg,
                   "erg");
  if (!(spec.settle.max_bead_speed_cm_s >= 0.0) ||
      !std::isfinite(spec.settle.max_bead_speed_cm_s)) {
    errors.push_back({"settle_max_bead_speed_cm_s", "[0, inf) cm/s (0: not checked)",
                      spec.settle.max_bead_speed_cm_s});
  }
  if (!(spec.settle.max_time_s >= 0.0) || !std::isfinite(spec.settle.max_time_s)) {
    errors.push_back({"settle_max_time_s", "[0, inf) s", spec.settle.max_time_s});
  }
  require_positive(errors, "settle_check_interval_s", spec.settle.check_interval_s, "s");
  require_positive(errors, "max_discharge_time_s", spec.limits.max_time_s, "s");
  require_positive(errors, "clog_time_s", spec.limits.clog_time_s, "s");
  if (spec.flow.beads_per_block < 1) {
    errors.push_back({"beads_per_block", "[1, inf)", double(spec.flow.beads_per_block)});
  }
  if (spec.flow.skip_blocks < 0) {
    errors.push_back({"skip_blocks", "[0, inf)", double(spec.flow.skip_blocks)});
  }
  if (spec.flow.blocks < 1) errors.push_back({"blocks", "[1, inf)", double(spec.flow.blocks)});
  if (spec.profiles.velocity_bins < 1 || spec.profiles.velocity_bins > 1000) {
    errors.push_back({"profile_bins", "[1, 1000]", double(spec.profiles.velocity_bins)});
  }
  if (spec.profiles.occupancy_bins < 1 || spec.profiles.occupancy_bins > 100000) {
    errors.push_back({"occupancy_bins", "[1, 100000]", double(spec.profiles.occupancy_bins)});
  }
  require_positive(errors, "frame_interval_s", spec.profiles.frame_interval_s, "s");
  if (!(spec.snapshots.every_s >= 0.0) || !std::isfinite(spec.snapshots.every_s)) {
    errors.push_back({"snapshot_every_s", "[0, inf) s", spec.snapshots.every_s});
  }
  return errors;
}

}  // namespace siloflow::protocol
