#include "wire/run_report.h"

#include <cstdio>
#include <sstream>

#include "core/dem/material.h"
#include "core/dem/simulation_config.h"

#ifndef SILOFLOW_ENGINE_VERSION
#define SILOFLOW_ENGINE_VERSION "unknown"
#endif

namespace siloflow::wire {

nlohmann::ordered_json resolved_parameters(const protocol::DischargeSpec& spec) {
  const auto& m = spec.simulation.material;
  const auto& s = spec.simulation.silo;
  const auto& n = spec.simulation.numerics;
  const auto c = dem::derive_contact_constants(m);
  nlohmann::ordered_json p;
  p["width_cm"] = s.width_cm;
  p["orifice_radius_cm"] = s.orifice_radius_cm;
  p["hopper_angle_deg"] = s.hopper_angle_deg;
  p["gap_over_d"] = s.gap_over_d;
  p["gap_cm"] = s.gap_over_d * m.diameter_cm;
  p["plate_friction"] = m.plate_friction;
  p["friction"] = m.friction;
  p["diameter_cm"] = m.diameter_cm;
  p["density_g_cm3"] = m.density_g_cm3;
  p["bead_mass_g"] = c.mass_g;
  p["normal_stiffness_g_s2"] = m.normal_stiffness_g_s2;
  p["restitution"] = m.restitution;
  p["tangential_stiffness_ratio"] = m.tangential_stiffness_ratio;
  p["damping_ratio"] = m.damping_ratio;
  p["normal_damping_g_s"] = c.gamma_n_g_s;
  p["collision_time_s"] = c.collision_time_s;
  p["time_step_s"] = dem::resolved_time_step_s(spec.simulation);
  p["skin_over_d"] = n.skin_over_d;
  p["max_overlap_over_d"] = n.max_overlap_over_d;
  p["removal_depth_over_d"] = n.removal_depth_over_d;
  p["reinject"] = n.reinject;
  p["bead_count"] = spec.fill.fill_height_cm > 0.0 ? 0 : spec.fill.bead_count;
  p["fill_height_cm"] = spec.fill.fill_height_cm;
  p["fill_spacing_over_d"] = spec.fill.spacing_over_d;
  p["fill_speed_cm_s"] = spec.fill.speed_cm_s;
  p["settle_energy_per_bead_erg"] = spec.settle.kinetic_energy_per_bead_erg;
  p["settle_max_time_s"] = spec.settle.max_time_s;
  p["max_discharge_time_s"] = spec.limits.max_time_s;
  p["clog_time_s"] = spec.limits.clog_time_s;
  p["beads_per_block"] = spec.flow.beads_per_block;
  p["skip_blocks"] = spec.flow.skip_blocks;
  p["blocks"] = spec.flow.blocks;
  p["profile_bins"] = spec.profiles.velocity_bins;
  p["occupancy_bins"] = spec.profiles.occupancy_bins;
  p["frame_interval_s"] = spec.profiles.frame_interval_s;
  return p;
}

nlohmann::ordered_json run_report_json(const protocol::DischargeSpec& spec,
                                       const protocol::DischargeResult& r) {
  const nlohmann::ordered_json p = resolved_parameters(spec);

  nlohmann::ordered_json j;
  j["engine_version"] = SILOFLOW_ENGINE_VERSION;
  j["seed"] = spec.simulation.seed;
  j["threads"] = r.threads;
  j["parameters"] = p;
  j["beads_initial"] = r.beads_initial;
  j["settling"] = {{"ended_by", protocol::to_string(r.settle_end)},
                   {"time_s", r.settle_time_s},
                   {"kinetic_energy_per_bead_erg", r.settle_kinetic_energy_per_bead_erg}};
  nlohmann::ordered_json discharge = {{"ended_by", protocol::to_string(r.end)},
                                      {"time_s", r.discharge_time_s},
                                      {"crossings", r.crossings},
                                      {"beads_above_exit", r.beads_above_exit},
                                      {"beads_reinjected", r.beads_reinjected}};
  discharge["clog_time_s"] = r.clog_time_s >= 0 ? nlohmann::ordered_json(r.clog_time_s) : nullptr;
  j["discharge"] = discharge;
  nlohmann::ordered_json blocks = nlohmann::ordered_json::array();
  nlohmann::ordered_json windows = nlohmann::ordered_json::array();
  for (const auto& b : r.flow.blocks) {
    blocks.push_back(b.rate_beads_per_s);
    windows.push_back({b.t_start_s, b.t_end_s});
  }
  j["flow_rate"] = {{"mean_beads_per_s", r.flow.mean_beads_per_s},
                    {"std_beads_per_s", r.flow.std_beads_per_s},
                    {"sem_beads_per_s", r.flow.sem_beads_per_s},
                    {"mass_g_per_s", r.flow.mass_g_per_s},
                    {"complete", r.flow.complete},
                    {"blocks", blocks},
                    {"block_windows_s", windows}};
  j["profiles"] = {
      {"x_over_r", r.profiles.x_over_r}, {"x_cm", r.profiles.x_cm},
      {"phi", r.profiles.phi},           {"vz_cm_s", r.profiles.vz_cm_s},
      {"vx_cm_s", r.profiles.vx_cm_s},   {"counts", r.profiles.counts},
      {"frames", r.profiles.frames},     {"crossings_in_window", r.profiles.crossings.size()}};
  // The raw crossings of the window (t from the opening), for fluctuation analysis and export.
  nlohmann::ordered_json ct = nlohmann::ordered_json::array(), cx = ct, cvx = ct, cvz = ct;
  for (const auto& c : r.profiles.crossings) {
    ct.push_back(c.time_s);
    cx.push_back(c.x_cm);
    cvx.push_back(c.vx_cm_s);
    cvz.push_back(c.vz_cm_s);
  }
  j["crossings"] = {{"t_s", ct}, {"x_cm", cx}, {"vx_cm_s", cvx}, {"vz_cm_s", cvz}};
  auto value = [](const measure::FitValue& v) {
    return nlohmann::ordered_json{{"value", v.value}, {"error", v.error}};
  };
  nlohmann::ordered_json fit;
  const auto& vf = r.velocity_fit;
  const auto& pf = r.solid_fraction_fit;
  fit["a"] = vf ? value(vf->exponent) : nlohmann::ordered_json(nullptr);
  fit["b"] = pf ? value(pf->exponent) : nlohmann::ordered_json(nullptr);
  fit["phi_c"] = pf ? value(pf->centre) : nlohmann::ordered_json(nullptr);
  fit["v_c"] = vf ? value(vf->centre) : nlohmann::ordered_json(nullptr);
  fit["j_c"] = vf && pf ? value(measure::centre_flux(*pf, *vf)) : nlohmann::ordered_json(nullptr);
  fit["units"] = {{"v_c", "cm/s"}, {"j_c", "cm/s"}};
  nlohmann::ordered_json fit_errors = nlohmann::ordered_json::array();
  if (!r.solid_fraction_fit_error.empty()) fit_errors.push_back(r.solid_fraction_fit_error);
  if (!r.velocity_fit_error.empty()) fit_errors.push_back(r.velocity_fit_error);
  fit["errors"] = fit_errors;
  j["fit"] = fit;
  if (r.fluctuations) {
    const auto& f = *r.fluctuations;
    j["fluctuations"] = {
        {"samples", f.samples},
        {"std_dvx_cm_s", f.std_dvx_cm_s},
        {"std_dvz_cm_s", f.std_dvz_cm_s},
        {"correlation", f.correlation},
        {"shapiro_wilk_dvx",
         {{"w", f.normality_dvx.w}, {"p", f.normality_dvx.p_value}, {"n", f.normality_dvx.n}}},
        {"shapiro_wilk_dvz",
         {{"w", f.normality_dvz.w}, {"p", f.normality_dvz.p_value}, {"n", f.normality_dvz.n}}},
        {"std_dvz_by_x", {{"x_over_r", f.x_over_r}, {"std_cm_s", f.std_dvz_by_x}}}};
  } else {
    j["fluctuations"] = {
        {"error", r.fluctuations_error.empty() ? r.velocity_fit_error : r.fluctuations_error}};
  }
  j["snapshots_written"] = r.snapshots_written;
  j["steps"] = r.steps;
  j["sim_time_s"] = r.settle_time_s + r.discharge_time_s;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

namespace {

std::string profile_text(const protocol::DischargeResult& r) {
  char buf[256];
  std::string out;
  auto line = [&](const char* name, const std::optional<measure::ProfileFit>& fit,
                  const std::string& error, const char* centre, const char* unit, const char* exp) {
    if (fit) {
      std::snprintf(buf, sizeof buf, "  %-9s  %s = %.4g +- %.2g%s, %s = %.3f +- %.3f\n", name,
                    centre, fit->centre.value, fit->centre.error, unit, exp, fit->exponent.value,
                    fit->exponent.error);
    } else {
      std::snprintf(buf, sizeof buf, "  %-9s  not fitted: %s\n", name, error.c_str());
    }
    out += buf;
  };
  out += "  exit-line profiles over the measured blocks (" +
         std::to_string(r.profiles.crossings.size()) + " crossings, " +
         std::to_string(r.profiles.frames) + " frames):\n";
  line("phi(x):", r.solid_fraction_fit, r.solid_fraction_fit_error, "phi_c", "", "b");
  line("v_z(x):", r.velocity_fit, r.velocity_fit_error, "v_c", " cm/s", "a");
  if (r.velocity_fit && r.solid_fraction_fit) {
    const auto j = measure::centre_flux(*r.solid_fraction_fit, *r.velocity_fit);
    std::snprintf(buf, sizeof buf, "  %-9s  J_c = phi_c v_c = %.4g +- %.2g cm/s\n",
                  "flux:", j.value, j.error);
    out += buf;
  }
  if (r.fluctuations) {
    const auto& f = *r.fluctuations;
    std::snprintf(buf, sizeof buf,
                  "  %-9s  std dv_x = %.3g cm/s, std dv_z = %.3g cm/s, corr = %.3f; Shapiro-Wilk "
                  "p = %.3g (x), %.3g (z)\n",
                  "noise:", f.std_dvx_cm_s, f.std_dvz_cm_s, f.correlation, f.normality_dvx.p_value,
                  f.normality_dvz.p_value);
    out += buf;
  }
  return out;
}

}  // namespace

std::string run_report_text(const protocol::DischargeSpec& spec, const protocol::DischargeResult& r) {
  const auto& s = spec.simulation.silo;
  const auto& m = spec.simulation.material;
  char buf[512];
  std::ostringstream o;
  std::snprintf(buf, sizeof buf,
                "siloflow %s  W = %g cm  R = %g cm  beta = %g deg  gap = %.3g d  mu_w = %g\n",
                SILOFLOW_ENGINE_VERSION, s.width_cm, s.orifice_radius_cm, s.hopper_angle_deg,
                s.gap_over_d, m.plate_friction);
  o << buf;
  std::snprintf(buf, sizeof buf, "  beads %lld, seed %llu, dt = %.4g s, %d thread%s\n",
                static_cast<long long>(r.beads_initial),
                static_cast<unsigned long long>(spec.simulation.seed), r.time_step_s, r.threads,
                r.threads == 1 ? "" : "s");
  o << buf;
  std::snprintf(buf, sizeof buf, "  settled:   %.3f s (%s, KE %.2e erg per bead)\n",
                r.settle_time_s,
                r.settle_end == protocol::SettleEnd::kEnergyThreshold ? "energy below threshold"
                                                                 : "time limit reached",
                r.settle_kinetic_energy_per_bead_erg);
  o << buf;
  std::snprintf(buf, sizeof buf, "  discharge: %.3f s, %s; %lld beads crossed the exit\n",
                r.discharge_time_s, protocol::to_string(r.end), static_cast<long long>(r.crossings));
  o << buf;
  if (r.end == protocol::DischargeEnd::kClogged) {
    std::snprintf(buf, sizeof buf, "  clogged at t = %.3f s (last crossing)\n", r.clog_time_s);
    o << buf;
  }
  if (!r.flow.blocks.empty()) {
    std::snprintf(buf, sizeof buf,
                  "  flow rate: Q = %.0f +- %.0f beads/s (std; s.e.m. %.0f) = %.3f g/s over %zu "
                  "blocks of %d%s\n",
                  r.flow.mean_beads_per_s, r.flow.std_beads_per_s, r.flow.sem_beads_per_s,
                  r.flow.mass_g_per_s, r.flow.blocks.size(), spec.flow.beads_per_block,
                  r.flow.complete ? "" : " (incomplete)");
  } else {
    std::snprintf(buf, sizeof buf, "  flow rate: no block measured\n");
  }
  o << buf;
  o << profile_text(r);
  std::snprintf(buf, sizeof buf, "  cost:      %lld steps in %.1f s wall time\n",
                static_cast<long long>(r.steps), r.wall_time_s);
  o << buf;
  return o.str();
}

}  // namespace siloflow::wire
