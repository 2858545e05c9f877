#include "wire/spec_convert.h"

#include "core/protocol/parameter_limits.h"

namespace siloflow::wire {

protocol::DischargeSpec to_discharge_spec(const v1::JobSpec& j) {
  protocol::DischargeSpec s;
  auto& m = s.simulation.material;
  auto& g = s.simulation.silo;
  auto& n = s.simulation.numerics;
#define SILOFLOW_TAKE(field, target) \
  if (j.has_##field()) target = j.field()
  SILOFLOW_TAKE(width_cm, g.width_cm);
  SILOFLOW_TAKE(orifice_radius_cm, g.orifice_radius_cm);
  SILOFLOW_TAKE(hopper_angle_deg, g.hopper_angle_deg);
  SILOFLOW_TAKE(gap_over_d, g.gap_over_d);
  SILOFLOW_TAKE(plate_friction, m.plate_friction);
  SILOFLOW_TAKE(diameter_cm, m.diameter_cm);
  SILOFLOW_TAKE(density_g_cm3, m.density_g_cm3);
  SILOFLOW_TAKE(normal_stiffness_g_s2, m.normal_stiffness_g_s2);
  SILOFLOW_TAKE(restitution, m.restitution);
  SILOFLOW_TAKE(friction, m.friction);
  SILOFLOW_TAKE(tangential_stiffness_ratio, m.tangential_stiffness_ratio);
  SILOFLOW_TAKE(damping_ratio, m.damping_ratio);
  SILOFLOW_TAKE(bead_count, s.fill.bead_count);
  SILOFLOW_TAKE(fill_height_cm, s.fill.fill_height_cm);
  SILOFLOW_TAKE(reinject, n.reinject);
  SILOFLOW_TAKE(time_step_s, n.time_step_s);
  SILOFLOW_TAKE(skin_over_d, n.skin_over_d);
  SILOFLOW_TAKE(max_overlap_over_d, n.max_overlap_over_d);
  SILOFLOW_TAKE(removal_depth_over_d, n.removal_depth_over_d);
  SILOFLOW_TAKE(settle_energy_per_bead_erg, s.settle.kinetic_energy_per_bead_erg);
  SILOFLOW_TAKE(settle_max_time_s, s.settle.max_time_s);
  SILOFLOW_TAKE(settle_max_bead_speed_cm_s, s.settle.max_bead_speed_cm_s);
  SILOFLOW_TAKE(max_discharge_time_s, s.limits.max_time_s);
  SILOFLOW_TAKE(clog_time_s, s.limits.clog_time_s);
  SILOFLOW_TAKE(beads_per_block, s.flow.beads_per_block);
  SILOFLOW_TAKE(skip_blocks, s.flow.skip_blocks);
  SILOFLOW_TAKE(blocks, s.flow.blocks);
  SILOFLOW_TAKE(profile_bins, s.profiles.velocity_bins);
  SILOFLOW_TAKE(frame_interval_s, s.profiles.frame_interval_s);
#undef SILOFLOW_TAKE
  if (j.has_seed()) s.simulation.seed = s.fill.seed = j.seed();
  return s;
}

std::vector<dem::ParameterError> validate(const v1::JobSpec& j) {
  std::vector<dem::ParameterError> errors;
  // (0, inf) is refused as the field's own range would be; the limits then say how far.
  auto positive_if_given = [&](bool has, const char* field, double v, const char* unit) {
    if (has && !(v > 0.0)) errors.push_back({field, std::string("(0, inf) ") + unit, v});
  };
  positive_if_given(j.has_time_step_s(), "time_step_s", j.time_step_s(), "s (unset: t_c/50)");
  positive_if_given(j.has_fill_height_cm(), "fill_height_cm", j.fill_height_cm(),
                    "cm (unset: fill by bead_count)");
  positive_if_given(j.has_settle_max_bead_speed_cm_s(), "settle_max_bead_speed_cm_s",
                    j.settle_max_bead_speed_cm_s(), "cm/s (unset: not checked)");
  if (j.has_threads() && (j.threads() < 1 || j.threads() > 256)) {
    errors.push_back({"threads", "[1, 256]", double(j.threads())});
  }
  if (!errors.empty()) return errors;
  return protocol::validate(to_discharge_spec(j));
}

v1::JobSpec to_job_spec(const protocol::DischargeSpec& s, int threads) {
  v1::JobSpec j;
  const auto& m = s.simulation.material;
  const auto& g = s.simulation.silo;
  const auto& n = s.simulation.numerics;
  j.set_width_cm(g.width_cm);
  j.set_orifice_radius_cm(g.orifice_radius_cm);
  j.set_hopper_angle_deg(g.hopper_angle_deg);
  j.set_gap_over_d(g.gap_over_d);
  j.set_plate_friction(m.plate_friction);
  j.set_diameter_cm(m.diameter_cm);
  j.set_density_g_cm3(m.density_g_cm3);
  j.set_normal_stiffness_g_s2(m.normal_stiffness_g_s2);
  j.set_restitution(m.restitution);
  j.set_friction(m.friction);
  j.set_tangential_stiffness_ratio(m.tangential_stiffness_ratio);
  j.set_damping_ratio(m.damping_ratio);
  // A fill is by count or by height: the one not used stays unset.
  if (s.fill.fill_height_cm != 0.0) {
    j.set_fill_height_cm(s.fill.fill_height_cm);
  } else {
    j.set_bead_count(s.fill.bead_count);
  }
  j.set_seed(s.simulation.seed);
  j.set_reinject(n.reinject);
  if (n.time_step_s > 0.0) j.set_time_step_s(n.time_step_s);
  j.set_skin_over_d(n.skin_over_d);
  j.set_max_overlap_over_d(n.max_overlap_over_d);
  j.set_removal_depth_over_d(n.removal_depth_over_d);
  j.set_settle_energy_per_bead_erg(s.settle.kinetic_energy_per_bead_erg);
  j.set_settle_max_time_s(s.settle.max_time_s);
  // Unset when not checked, like dt when derived: a run without it keeps the key it always had.
  if (s.settle.max_bead_speed_cm_s > 0.0) {
    j.set_settle_max_bead_speed_cm_s(s.settle.max_bead_speed_cm_s);
  }
  j.set_max_discharge_time_s(s.limits.max_time_s);
  j.set_clog_time_s(s.limits.clog_time_s);
  j.set_beads_per_block(s.flow.beads_per_block);
  j.set_skip_blocks(s.flow.skip_blocks);
  j.set_blocks(s.flow.blocks);
  j.set_profile_bins(s.profiles.velocity_bins);
  j.set_frame_interval_s(s.profiles.frame_interval_s);
  if (threads > 0) j.set_threads(threads);  // else the worker's own --threads
  return j;
}

JobCost job_cost(const v1::JobSpec& valid_spec) {
  const auto ds = to_discharge_spec(valid_spec);
  JobCost cost;
  cost.beads = static_cast<double>(protocol::bead_count_bound(ds));
  cost.steps =
      (ds.settle.max_time_s + ds.limits.max_time_s) / dem::resolved_time_step_s(ds.simulation);
  return cost;
}

double sweep_size(const v1::SweepRequest& sweep) {
  double points = 1.0;
  for (int n : {sweep.hopper_angle_deg_size(), sweep.orifice_radius_cm_size(),
                sweep.gap_over_d_size(), sweep.plate_friction_size(), sweep.seeds_size()}) {
    points *= n > 0 ? n : 1;
  }
  return points;
}

}  // namespace siloflow::wire
