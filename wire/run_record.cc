#include "wire/run_record.h"

#include <pwd.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "wire/run_report.h"

namespace siloflow::wire {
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

std::string job_key(const std::string& engine_version, std::uint64_t seed,
                    const nlohmann::ordered_json& parameters) {
  return storage::fingerprint(engine_version + "|" + std::to_string(seed) + "|" +
                              canonical_parameters(parameters));
}

std::string job_key(const protocol::DischargeSpec& spec) {
  return job_key(SILOFLOW_ENGINE_VERSION, spec.simulation.seed, resolved_parameters(spec));
}

storage::RunRecord run_record_from_report(const nlohmann::ordered_json& j,
                                          const std::string& owner) {
  auto optional = [](const nlohmann::ordered_json& v) -> std::optional<double> {
    if (v.is_null()) return std::nullopt;
    return v.get<double>();
  };
  storage::RunRecord rec;
  const auto& p = j.at("parameters");
  rec.parameters_json = canonical_parameters(p);
  rec.engine_version = j.at("engine_version").get<std::string>();
  rec.seed = j.at("seed").get<std::uint64_t>();
  rec.job_key = job_key(rec.engine_version, rec.seed, p);
  rec.owner = owner;
  rec.state = j.at("discharge").at("ended_by").get<std::string>();
  rec.beta_deg = p.at("hopper_angle_deg").get<double>();
  rec.orifice_radius_cm = p.at("orifice_radius_cm").get<double>();
  rec.gap_over_d = p.at("gap_over_d").get<double>();
  rec.wall_friction = p.at("plate_friction").get<double>();
  rec.width_cm = p.at("width_cm").get<double>();
  rec.bead_count = j.at("beads_initial").get<std::int64_t>();
  const auto& flow = j.at("flow_rate");
  const auto& blocks = flow.at("blocks");
  const auto& windows = flow.at("block_windows_s");
  if (!blocks.empty()) {
    rec.flow_rate_beads_per_s = flow.at("mean_beads_per_s").get<double>();
    rec.flow_rate_std_beads_per_s = flow.at("std_beads_per_s").get<double>();
  }
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    rec.blocks.push_back({static_cast<int>(k), windows[k][0].get<double>(),
                          windows[k][1].get<double>(), blocks[k].get<double>()});
  }
  const auto& fit = j.at("fit");
  auto value = [&](const char* key) {
    return fit.at(key).is_null() ? std::nullopt : optional(fit.at(key).at("value"));
  };
  rec.a = value("a");
  rec.b = value("b");
  rec.phi_c = value("phi_c");
  rec.v_c_cm_s = value("v_c");
  const auto& pr = j.at("profiles");
  for (std::size_t k = 0; k < pr.at("x_cm").size(); ++k) {
    rec.profile.push_back({pr["x_over_r"][k].get<double>(), pr["x_cm"][k].get<double>(),
                           pr["phi"][k].get<double>(), pr["vz_cm_s"][k].get<double>(),
                           pr["vx_cm_s"][k].get<double>(), pr["counts"][k].get<int>()});
  }
  rec.result_json = j.dump();
  return rec;
}

}  // namespace siloflow::wire
