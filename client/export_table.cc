#include "client/export_table.h"

#include "client/json_output.h"
#include "client/units.h"
#include "storage/run_columns.h"

namespace siloflow::cli {
namespace {

using Json = nlohmann::ordered_json;

std::string csv_cell(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_number_float()) return storage::number_text(v.get<double>());
  if (v.is_string()) {
    const auto s = v.get<std::string>();
    return s.find_first_of(",\"\n") == std::string::npos ? s : Json(s).dump();
  }
  return v.dump();
}

void add_blocks(const v1::RunResult& run, std::vector<Json>& rows) {
  for (const auto& b : run.report().flow_rate().blocks()) {
    rows.push_back({{"run_id", run.summary().run_id()},
                    {"index", b.index()},
                    {"t_start_s", b.t_start_s()},
                    {"t_end_s", b.t_end_s()},
                    {"rate_beads_per_s", b.rate_beads_per_s()}});
  }
}

void add_profiles(const v1::RunResult& run, std::vector<Json>& rows) {
  const auto& p = run.report().profiles();
  for (int k = 0; k < p.x_over_r_size(); ++k) {
    rows.push_back({{"run_id", run.summary().run_id()},
                    {"bin", k},
                    {"x_over_r", p.x_over_r(k)},
                    {"x_cm", k < p.x_cm_size() ? Json(p.x_cm(k)) : Json(nullptr)},
                    {"phi", p.phi(k)},
                    {"vz_cm_s", p.vz_cm_s(k)},
                    {"vx_cm_s", p.vx_cm_s(k)},
                    {"counts", p.counts(k)}});
  }
}

void add_crossings(const v1::RunResult& run, std::vector<Json>& rows) {
  const auto& c = run.report().crossings();
  for (int k = 0; k < c.t_s_size(); ++k) {
    rows.push_back({{"run_id", run.summary().run_id()},
                    {"t_s", c.t_s(k)},
                    {"x_cm", c.x_cm(k)},
                    {"vx_cm_s", c.vx_cm_s(k)},
                    {"vz_cm_s", c.vz_cm_s(k)}});
  }
}

}  // namespace

void check_export_kind(const std::string& what, const char* option) {
  if (what != "runs" && what != "blocks" && what != "profiles" && what != "crossings") {
    throw UsageError(std::string(option) + ": '" + what +
                     "' is not runs, blocks, profiles or crossings");
  }
}

ExportTable export_table(const std::string& what, const std::vector<v1::RunResult>& runs) {
  check_export_kind(what, "what");
  ExportTable t;
  if (what == "runs") {
    for (const auto* c : storage::run_columns()) t.header.push_back(c->name());
    for (const auto& r : runs) t.rows.push_back(row_json(r.summary()));
  } else if (what == "blocks") {
    t.header = {"run_id", "index", "t_start_s", "t_end_s", "rate_beads_per_s"};
    for (const auto& r : runs) add_blocks(r, t.rows);
  } else if (what == "profiles") {
    t.header = {"run_id", "bin", "x_over_r", "x_cm", "phi", "vz_cm_s", "vx_cm_s", "counts"};
    for (const auto& r : runs) add_profiles(r, t.rows);
  } else {
    t.header = {"run_id", "t_s", "x_cm", "vx_cm_s", "vz_cm_s"};
    for (const auto& r : runs) add_crossings(r, t.rows);
  }
  return t;
}

void write_export(std::ostream& out, const ExportTable& table, bool csv) {
  if (!csv) {
    out << Json(table.rows).dump(2) << "\n";
    return;
  }
  const auto& header = table.header;
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
  out << "\n";
  for (const auto& r : table.rows) {
    for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << csv_cell(r[header[i]]);
    out << "\n";
  }
}

}  // namespace siloflow::cli
