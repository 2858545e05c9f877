#include "storage/run_row.h"

#include <google/protobuf/util/json_util.h>

#include <nlohmann/json.hpp>

#include "core/measure/flow_rate_drift.h"
#include "core/measure/flow_rate_error.h"
#include "storage/sqlite_db.h"

namespace siloflow::storage {
namespace {

// The rates of a report's flow-rate blocks, in order (beads/s).
std::vector<double> block_rates_of(const v1::FlowRate& flow) {
  std::vector<double> rates;
  rates.reserve(static_cast<std::size_t>(flow.blocks_size()));
  for (const auto& b : flow.blocks()) rates.push_back(b.rate_beads_per_s());
  return rates;
}

}  // namespace

v1::RunSummary summary_of(const v1::RunReport& r) {
  v1::RunSummary s;
  const auto& p = r.parameters();
  s.set_state(r.discharge().ended_by());
  s.set_hopper_angle_deg(p.hopper_angle_deg());
  s.set_orifice_radius_cm(p.orifice_radius_cm());
  s.set_gap_over_d(p.gap_over_d());
  s.set_plate_friction(p.plate_friction());
  s.set_width_cm(p.width_cm());
  s.set_diameter_cm(p.diameter_cm());
  s.set_bead_count(r.beads_initial());
  s.set_reinject(p.reinject());
  s.set_seed(r.seed());
  s.set_engine_version(r.engine_version());
  const auto& flow = r.flow_rate();
  s.set_blocks_measured(flow.blocks_size());
  if (flow.blocks_size() > 0) {
    s.set_flow_rate_mean_beads_per_s(flow.mean_beads_per_s());
    s.set_flow_rate_std_beads_per_s(flow.std_beads_per_s());
    s.set_flow_rate_sem_beads_per_s(flow.sem_beads_per_s());
    s.set_flow_rate_mass_g_per_s(flow.mass_g_per_s());
  }
  if (const auto drift = measure::flow_rate_drift(block_rates_of(flow))) {
    s.set_flow_rate_drift(drift->relative);
    s.set_flow_rate_drift_error(drift->relative_error);
    s.set_steady_flow(measure::is_steady(*drift));
  }
  const auto& fit = r.fit();
  if (fit.has_a()) s.set_a(fit.a().value());
  if (fit.has_b()) s.set_b(fit.b().value());
  if (fit.has_phi_c()) s.set_phi_c(fit.phi_c().value());
  if (fit.has_v_c_cm_s()) s.set_v_c_cm_s(fit.v_c_cm_s().value());
  if (fit.has_j_c_cm_s()) s.set_j_c_cm_s(fit.j_c_cm_s().value());
  return s;
}

void take_flow_rate_error(v1::RunReport& report) {
  if (report.flow_rate().blocks_size() < 2) return;
  report.mutable_flow_rate()->set_sem_beads_per_s(
      measure::flow_rate_sem(block_rates_of(report.flow_rate())));
}

namespace {

using Json = nlohmann::json;

void drop_nulls(Json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (it->is_null()) {
        it = j.erase(it);
      } else {
        drop_nulls(*it);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) drop_nulls(e);
  }
}

void rename(Json& object, const char* from, const char* to) {
  if (!object.is_object() || !object.contains(from)) return;
  object[to] = object[from];
  object.erase(from);
}

}  // namespace

v1::RunReport report_from_legacy_json(const std::string& text) {
  Json j = Json::parse(text, nullptr, false);
  if (!j.is_object()) throw StoreError("a stored report is not a JSON object");
  drop_nulls(j);
  // The constants the engine derived were parameters then.
  Json derived = Json::object();
  if (j.contains("parameters")) {
    auto& p = j["parameters"];
    for (const char* k :
         {"gap_cm", "bead_mass_g", "normal_damping_g_s", "collision_time_s", "occupancy_bins"}) {
      if (p.contains(k)) derived[k] = p[k];
    }
    if (p.contains("time_step_s")) derived["time_step_s"] = p["time_step_s"];
  }
  j["derived"] = derived;
  if (j.contains("flow_rate")) {
    auto& f = j["flow_rate"];
    Json blocks = Json::array();
    const Json rates = f.value("blocks", Json::array());
    const Json windows = f.value("block_windows_s", Json::array());
    for (std::size_t k = 0; k < rates.size() && k < windows.size(); ++k) {
      blocks.push_back({{"index", k},
                        {"t_start_s", windows[k][0]},
                        {"t_end_s", windows[k][1]},
                        {"rate_beads_per_s", rates[k]}});
    }
    f["blocks"] = blocks;
    f.erase("block_windows_s");
  }
  if (j.contains("profiles")) rename(j["profiles"], "crossings_in_window", "crossings");
  if (j.contains("fit")) {
    rename(j["fit"], "v_c", "v_c_cm_s");
    rename(j["fit"], "j_c", "j_c_cm_s");
  }
  if (j.contains("fluctuations") && j["fluctuations"].contains("std_dvz_by_x")) {
    auto& f = j["fluctuations"];
    const Json by_x = f["std_dvz_by_x"];
    f["x_over_r"] = by_x.value("x_over_r", Json::array());
    f["std_dvz_cm_s_by_x"] = by_x.value("std_cm_s", Json::array());
    f.erase("std_dvz_by_x");
  }
  v1::RunReport report;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // units notes and fill details the message leaves out
  const auto status = google::protobuf::util::JsonStringToMessage(j.dump(), &report, options);
  if (!status.ok()) throw StoreError("a stored report cannot be read: " + status.ToString());
  return report;
}

}  // namespace siloflow::storage
