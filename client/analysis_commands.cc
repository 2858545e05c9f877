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

#include "client/export_table.h"
#include "client/json_output.h"
#include "client/units.h"
#include "storage/run_columns.h"
#include "wire/cross_run_analysis.h"

namespace siloflow::cli {
namespace {

using Json = nlohmann::ordered_json;

std::ostream& open_out(const std::string& path, std::ofstream& file) {
  if (path.empty()) return std::cout;
  file.open(path);
  if (!file) throw UsageError("--out: cannot write " + path);
  return file;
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
  check_export_kind(o.what, "--what");
  const auto rows = source.runs(query.resolve());
  std::vector<v1::RunResult> runs;
  if (o.what == "runs") {  // the rows are all it needs: no run is fetched whole
    for (const auto& r : rows) *runs.emplace_back().mutable_summary() = r;
  } else {
    runs = whole_runs_of(source, rows);
  }
  std::ofstream file;
  write_export(open_out(o.out, file), export_table(o.what, runs), o.format == "csv");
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
