#include "wire/run_report.h"

#include <algorithm>

#include "core/dem/material.h"
#include "core/dem/simulation_config.h"
#include "wire/spec_convert.h"

#ifndef SILOFLOW_ENGINE_VERSION
#define SILOFLOW_ENGINE_VERSION "unknown"
#endif

namespace siloflow::wire {
namespace {

void set_fit(v1::FitValue* out, const measure::FitValue& v) {
  out->set_value(v.value);
  out->set_error(v.error);
}

v1::ProfileFits to_profile_fits(const protocol::DischargeResult& r) {
  v1::ProfileFits fit;
  const auto& vf = r.velocity_fit;
  const auto& pf = r.solid_fraction_fit;
  if (vf) {
    set_fit(fit.mutable_a(), vf->exponent);
    set_fit(fit.mutable_v_c_cm_s(), vf->centre);
  }
  if (pf) {
    set_fit(fit.mutable_b(), pf->exponent);
    set_fit(fit.mutable_phi_c(), pf->centre);
  }
  if (vf && pf) set_fit(fit.mutable_j_c_cm_s(), measure::centre_flux(*pf, *vf));
  if (!r.solid_fraction_fit_error.empty()) fit.add_errors(r.solid_fraction_fit_error);
  if (!r.velocity_fit_error.empty()) fit.add_errors(r.velocity_fit_error);
  return fit;
}

v1::Fluctuations to_fluctuations(const protocol::DischargeResult& r) {
  v1::Fluctuations out;
  if (!r.fluctuations) {
    out.set_error(r.fluctuations_error.empty() ? r.velocity_fit_error : r.fluctuations_error);
    return out;
  }
  const auto& f = *r.fluctuations;
  out.set_samples(f.samples);
  out.set_std_dvx_cm_s(f.std_dvx_cm_s);
  out.set_std_dvz_cm_s(f.std_dvz_cm_s);
  out.set_correlation(f.correlation);
  auto sw = [](v1::ShapiroWilk* o, const measure::ShapiroWilk& t) {
    o->set_w(t.w);
    o->set_p(t.p_value);
    o->set_n(t.n);
  };
  sw(out.mutable_shapiro_wilk_dvx(), f.normality_dvx);
  sw(out.mutable_shapiro_wilk_dvz(), f.normality_dvz);
  for (double x : f.x_over_r) out.add_x_over_r(x);
  for (double s : f.std_dvz_by_x) out.add_std_dvz_cm_s_by_x(s);
  return out;
}

}  // namespace

v1::JobSpec resolved_parameters(const protocol::DischargeSpec& spec) {
  v1::JobSpec p = to_job_spec(spec, 0);
  p.set_time_step_s(dem::resolved_time_step_s(spec.simulation));
  return p;
}

v1::FlowRateBlock to_flow_rate_block(const measure::FlowRateBlock& b) {
  v1::FlowRateBlock out;
  out.set_index(b.index);
  out.set_t_start_s(b.t_start_s);
  out.set_t_end_s(b.t_end_s);
  out.set_rate_beads_per_s(b.rate_beads_per_s);
  return out;
}

v1::ExitProfiles to_exit_profiles(const measure::ExitProfiles& p) {
  v1::ExitProfiles out;
  for (std::size_t k = 0; k < p.x_over_r.size(); ++k) {
    out.add_x_over_r(p.x_over_r[k]);
    out.add_x_cm(p.x_cm[k]);
    out.add_phi(p.phi[k]);
    out.add_vz_cm_s(p.vz_cm_s[k]);
    out.add_vx_cm_s(p.vx_cm_s[k]);
    out.add_counts(p.counts[k]);
  }
  out.set_frames(p.frames);
  out.set_crossings(static_cast<std::int64_t>(p.crossings.size()));
  return out;
}

v1::RunReport to_run_report(const protocol::DischargeSpec& spec,
                            const protocol::DischargeResult& r) {
  v1::RunReport out;
  out.set_engine_version(SILOFLOW_ENGINE_VERSION);
  out.set_seed(spec.simulation.seed);
  out.set_threads(r.threads);
  *out.mutable_parameters() = resolved_parameters(spec);
  const auto c = dem::derive_contact_constants(spec.simulation.material);
  auto* d = out.mutable_derived();
  d->set_gap_cm(spec.simulation.silo.gap_over_d * spec.simulation.material.diameter_cm);
  d->set_bead_mass_g(c.mass_g);
  d->set_normal_damping_g_s(c.gamma_n_g_s);
  d->set_collision_time_s(c.collision_time_s);
  d->set_time_step_s(r.time_step_s);
  d->set_occupancy_bins(spec.profiles.occupancy_bins);
  out.set_beads_initial(r.beads_initial);
  auto* settling = out.mutable_settling();
  settling->set_ended_by(protocol::to_string(r.settle_end));
  settling->set_time_s(r.settle_time_s);
  settling->set_kinetic_energy_per_bead_erg(r.settle_kinetic_energy_per_bead_erg);
  settling->set_max_bead_speed_cm_s(r.settle_max_bead_speed_cm_s);
  auto* discharge = out.mutable_discharge();
  discharge->set_ended_by(protocol::to_string(r.end));
  discharge->set_time_s(r.discharge_time_s);
  discharge->set_crossings(r.crossings);
  discharge->set_beads_above_exit(r.beads_above_exit);
  discharge->set_beads_reinjected(r.beads_reinjected);
  if (r.clog_time_s >= 0) discharge->set_clog_time_s(r.clog_time_s);
  auto* flow = out.mutable_flow_rate();
  flow->set_mean_beads_per_s(r.flow.mean_beads_per_s);
  flow->set_std_beads_per_s(r.flow.std_beads_per_s);
  flow->set_sem_beads_per_s(r.flow.sem_beads_per_s);
  flow->set_mass_g_per_s(r.flow.mass_g_per_s);
  flow->set_complete(r.flow.complete);
  for (const auto& b : r.flow.blocks) *flow->add_blocks() = to_flow_rate_block(b);
  *out.mutable_profiles() = to_exit_profiles(r.profiles);
  auto* crossings = out.mutable_crossings();
  for (const auto& x : r.profiles.crossings) {
    crossings->add_t_s(x.time_s);
    crossings->add_x_cm(x.x_cm);
    crossings->add_vx_cm_s(x.vx_cm_s);
    crossings->add_vz_cm_s(x.vz_cm_s);
  }
  *out.mutable_fit() = to_profile_fits(r);
  *out.mutable_fluctuations() = to_fluctuations(r);
  out.set_snapshots_written(r.snapshots_written);
  out.set_steps(r.steps);
  out.set_sim_time_s(r.settle_time_s + r.discharge_time_s);
  out.set_wall_time_s(r.wall_time_s);
  return out;
}

std::vector<measure::VelocityDeviation> velocity_deviations(const v1::RunResult& run) {
  const auto& s = run.summary();
  const auto& c = run.report().crossings();
  if (!s.has_v_c_cm_s() || !s.has_a()) return {};
  std::vector<dem::ExitCrossing> crossings;
  const int n = std::min({c.t_s_size(), c.x_cm_size(), c.vx_cm_s_size(), c.vz_cm_s_size()});
  for (int i = 0; i < n; ++i)
    crossings.push_back({c.t_s(i), i, c.x_cm(i), c.vx_cm_s(i), c.vz_cm_s(i)});
  measure::ProfileFit fit{};
  fit.centre.value = s.v_c_cm_s();
  fit.exponent.value = s.a();
  const auto& vx = run.report().profiles().vx_cm_s();
  return measure::velocity_deviations(crossings, std::vector<double>(vx.begin(), vx.end()), fit,
                                      s.orifice_radius_cm());
}

}  // namespace siloflow::wire
