#include "client/analysis_commands.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "client/json_output.h"
#include "client/units.h"
#include "storage/run_columns.h"
#include "wire/cross_run_analysis.h"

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

std::ostream& open_out(const std::string& path, std::ofstream& file) {
  if (path.empty()) return std::cout;
  file.open(path);
  if (!file) throw UsageError("--out: cannot write " + path);
  return file;
}

// Rows of one export, each a JSON object with the same keys: written as CSV (a header of the
// keys) or as a JSON array.
void write_rows(std::ostream& out, const std::vector<Json>& rows, bool csv,
                const std::vector<std::string>& header) {
  if (!csv) {
    out << Json(rows).dump(2) << "\n";
    return;
  }
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
  out << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << csv_cell(r[header[i]]);
    out << "\n";
  }
}

}  // namespace

std::vector<v1::RunResult> whole_runs_of(RunSource& source,
                                         const std::vector<v1::RunSummary>& rows) {
  std::vector<v1::RunResult> out;
  for (const auto& r : rows) {
    if (auto run = source.run(r.run_id())) out.push_back(std::move(*run));
  }
  return out;
}

int export_command(RunSource& source, const QueryOptions& query, const ExportOptions& o) {
  if (o.format != "csv" && o.format != "json") {
    throw UsageError("--format: '" + o.format + "' is not csv or json");
  }
  if (o.what != "runs" && o.what != "blocks" && o.what != "profiles" && o.what != "crossings") {
    throw UsageError("--what: '" + o.what + "' is not runs, blocks, profiles or crossings");
  }
  const auto rows = source.runs(query.resolve());
  std::ofstream file;
  std::ostream& out = open_out(o.out, file);
  std::vector<Json> table;
  std::vector<std::string> header;
  if (o.what == "runs") {
    for (const auto* c : storage::run_columns()) header.push_back(c->name());
    for (const auto& r : rows) table.push_back(row_json(r));
  } else if (o.what == "blocks") {
    header = {"run_id", "index", "t_start_s", "t_end_s", "rate_beads_per_s"};
    for (const auto& run : whole_runs_of(source, rows)) {
      for (const auto& b : run.report().flow_rate().blocks()) {
        table.push_back({{"run_id", run.summary().run_id()},
                         {"index", b.index()},
                         {"t_start_s", b.t_start_s()},
                         {"t_end_s", b.t_end_s()},
                         {"rate_beads_per_s", b.rate_beads_per_s()}});
      }
    }
  } else if (o.what == "profiles") {
    header = {"run_id", "bin", "x_over_r", "x_cm", "phi", "vz_cm_s", "vx_cm_s", "counts"};
    for (const auto& run : whole_runs_of(source, rows)) {
      const auto& p = run.report().profiles();
      for (int k = 0; k < p.x_over_r_size(); ++k) {
        table.push_back({{"run_id", run.summary().run_id()},
                         {"bin", k},
                         {"x_over_r", p.x_over_r(k)},
                         {"x_cm", k < p.x_cm_size() ? Json(p.x_cm(k)) : Json(nullptr)},
                         {"phi", p.phi(k)},
                         {"vz_cm_s", p.vz_cm_s(k)},
                         {"vx_cm_s", p.vx_cm_s(k)},
                         {"counts", p.counts(k)}});
      }
    }
  } else {
    header = {"run_id", "t_s", "x_cm", "vx_cm_s", "vz_cm_s"};
    for (const auto& run : whole_runs_of(source, rows)) {
      const auto& c = run.report().crossings();
      for (int k = 0; k < c.t_s_size(); ++k) {
        table.push_back({{"run_id", run.summary().run_id()},
                         {"t_s", c.t_s(k)},
                         {"x_cm", c.x_cm(k)},
                         {"vx_cm_s", c.vx_cm_s(k)},
                         {"vz_cm_s", c.vz_cm_s(k)}});
      }
    }
  }
  write_rows(out, table, o.format == "csv", header);
  if (!o.out.empty()) {
    std::fprintf(stderr, "wrote %zu runs' %s to %s\n", rows.size(), o.what.c_str(), o.out.c_str());
  }
  return 0;
}

namespace {

void print_fit_group(const v1::FitGroup& g) {
  std::printf("beta = %g deg, gap = %.3g d, mu_w = %g, d = %g cm: %d runs, %d with profile fits",
              g.hopper_angle_deg(), g.gap_over_d(), g.plate_friction(), g.diameter_cm(),
              g.run_ids_size(), g.runs_size());
  if (g.runs_size() > 0) {
    std::printf(", R = %g .. %g cm", g.runs(0).orifice_radius_cm(),
                g.runs(g.runs_size() - 1).orifice_radius_cm());
  }
  std::printf("\n");
  auto show = [](const char* name, bool has, const v1::FitValue& f, const char* unit) {
    if (has) std::printf("  %-9s = %.4g +- %.2g%s\n", name, f.value(), f.error(), unit);
  };
  show("gamma", g.has_gamma(), g.gamma(), "       (v_c = sqrt(2 gamma g R))");
  show("phi_inf", g.has_phi_inf(), g.phi_inf(),
       "       (phi_c = phi_inf (1 - alpha1 exp(-R/alpha2)))");
  show("alpha1", g.has_alpha1(), g.alpha1(), "");
  show("alpha2", g.has_alpha2_cm(), g.alpha2_cm(), " cm");
  show("Beverloo C", g.has_beverloo_c_beads_per_s_cm1_5(), g.beverloo_c_beads_per_s_cm1_5(),
       " beads/(s cm^1.5)  (Q = C (D - k d)^1.5)");
  show("Beverloo k", g.has_beverloo_k(), g.beverloo_k(), "");
  for (const auto& e : g.errors()) std::printf("  not fitted: %s\n", e.c_str());
  if (g.runs_size() == 0) return;
  if (g.runs(0).has_predicted_beads_per_s()) {
    std::printf("  law: a = %.3f, b = %.3f; Pearson r of measured and predicted Q = %.4f\n",
                g.mean_a(), g.mean_b(), g.pearson_r());
  }
  std::printf("  %8s %8s %14s %14s %7s\n", "run", "R (cm)", "Q measured", "Q predicted", "ratio");
  for (const auto& r : g.runs()) {
    char predicted[32] = "-", ratio[32] = "-";
    if (r.has_predicted_beads_per_s()) {
      std::snprintf(predicted, sizeof predicted, "%.0f", r.predicted_beads_per_s());
      std::snprintf(ratio, sizeof ratio, "%.3f", r.ratio());
    }
    std::printf("  %8lld %8.3f %14.0f %14s %7s\n", static_cast<long long>(r.run_id()),
                r.orifice_radius_cm(), r.measured_beads_per_s(), predicted, ratio);
  }
  std::printf("\n");
}

}  // namespace

int fit_command(RunSource& source, const QueryOptions& query, bool json) {
  const auto fits = source.fit(query.resolve());
  if (json) {
    std::cout << message_json(fits)["groups"].dump(2) << "\n";
    return 0;
  }
  for (const auto& g : fits.groups()) print_fit_group(g);
  if (fits.groups_size() == 0)
    std::fprintf(stderr, "no runs match in %s\n", source.where().c_str());
  return 0;
}

}  // namespace siloflow::cli
