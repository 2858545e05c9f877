#include "worker/run/run_record.h"

#include <pwd.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace siloflow::report {
namespace {

nlohmann::json canonical(const nlohmann::ordered_json& v) {
  if (v.is_object()) {
    nlohmann::json out = nlohmann::json::object();  // std::map: sorted keys
    for (auto it = v.begin(); it != v.end(); ++it) out[it.key()] = canonical(it.value());
    return out;
  }
  if (v.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : v) out.push_back(canonical(e));
    return out;
  }
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", v.get<double>());
    return std::strtod(buf, nullptr);
  }
  return v;
}

}  // namespace

std::string canonical_parameters(const nlohmann::ordered_json& parameters) {
  return canonical(parameters).dump();
}

std::string current_user() {
  if (const char* u = std::getenv("USER"); u && *u) return u;
  if (const passwd* pw = getpwuid(geteuid()); pw && pw->pw_name) return pw->pw_name;
  return "unknown";
}

storage::RunRecord make_run_record(const run::DischargeSpec& spec, const run::DischargeResult& r,
                                   const nlohmann::ordered_json& report, const std::string& owner) {
  storage::RunRecord rec;
  rec.parameters_json = canonical_parameters(report.at("parameters"));
  rec.engine_version = report.at("engine_version").get<std::string>();
  rec.seed = spec.simulation.seed;
  rec.job_key = storage::fingerprint(rec.engine_version + "|" + std::to_string(rec.seed) + "|" +
                                     rec.parameters_json);
  rec.owner = owner;
  rec.state = run::to_string(r.end);
  const auto& s = spec.simulation.silo;
  rec.beta_deg = s.hopper_angle_deg;
  rec.orifice_radius_cm = s.orifice_radius_cm;
  rec.gap_over_d = s.gap_over_d;
  rec.wall_friction = spec.simulation.material.plate_friction;
  rec.width_cm = s.width_cm;
  rec.bead_count = r.beads_initial;
  if (!r.flow.blocks.empty()) {
    rec.flow_rate_beads_per_s = r.flow.mean_beads_per_s;
    rec.flow_rate_std_beads_per_s = r.flow.std_beads_per_s;
  }
  if (r.velocity_fit)
    rec.a = r.velocity_fit->exponent.value, rec.v_c_cm_s = r.velocity_fit->centre.value;
  if (r.solid_fraction_fit) {
    rec.b = r.solid_fraction_fit->exponent.value;
    rec.phi_c = r.solid_fraction_fit->centre.value;
  }
  rec.result_json = report.dump();
  for (const auto& b : r.flow.blocks) {
    rec.blocks.push_back({b.index, b.t_start_s, b.t_end_s, b.rate_beads_per_s});
  }
  const auto& p = r.profiles;
  for (std::size_t k = 0; k < p.x_cm.size(); ++k) {
    rec.profile.push_back(
        {p.x_over_r[k], p.x_cm[k], p.phi[k], p.vz_cm_s[k], p.vx_cm_s[k], p.counts[k]});
  }
  return rec;
}

}  // namespace siloflow::report
