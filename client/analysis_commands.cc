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
#include <tuple>

#include "client/units.h"
#include "core/measure/cross_run_fit.h"
#include "wire/run_record.h"

namespace siloflow::cli {
namespace {

std::string num(const std::optional<double>& v) {
  if (!v) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", *v);
  return buf;
}

std::string num(double v) {
  return num(std::optional<double>(v));
}

// Runs that share β, ε and μ_w (rounded against float noise), in order of R.
using GroupKey = std::tuple<double, double, double>;
std::map<GroupKey, std::vector<const storage::RunRecord*>> group_runs(
    const std::vector<storage::RunRecord>& runs) {
  auto key = [](double v) { return std::round(v * 1e6) / 1e6; };
  std::map<GroupKey, std::vector<const storage::RunRecord*>> groups;
  for (const auto& r : runs) {
    groups[{key(r.beta_deg), key(r.gap_over_d), key(r.wall_friction)}].push_back(&r);
  }
  for (auto& [k, v] : groups) {
    std::sort(v.begin(), v.end(),
              [](auto* a, auto* b) { return a->orifice_radius_cm < b->orifice_radius_cm; });
  }
  return groups;
}

double bead_diameter(const storage::RunRecord& r) {
  const auto p = nlohmann::json::parse(r.parameters_json, nullptr, false);
  return p.is_discarded() ? 0.1 : p.value("diameter_cm", 0.1);
}

// The fits of a group, over its runs that have a flow rate and profile fits (listed in `used`,
// in the order of the fit's per-run vectors).
std::optional<measure::CrossRunFit> group_fit(
    const std::vector<const storage::RunRecord*>& runs, std::string* error,
    std::vector<const storage::RunRecord*>* used = nullptr) {
  std::vector<measure::RunSummary> s;
  for (const auto* r : runs) {
    if (!r->flow_rate_beads_per_s || !r->a || !r->b || !r->phi_c || !r->v_c_cm_s) continue;
    if (used) used->push_back(r);
    s.push_back(
        {r->orifice_radius_cm, *r->flow_rate_beads_per_s, *r->phi_c, *r->v_c_cm_s, *r->a, *r->b});
  }
  try {
    if (s.empty()) throw measure::FitError("no run of the group has its profile fits");
    return measure::fit_across_runs(s, bead_diameter(*runs.front()));
  } catch (const measure::FitError& e) {
    *error = e.what();
    return std::nullopt;
  }
}

std::ostream& open_out(const std::string& path, std::ofstream& file) {
  if (path.empty()) return std::cout;
  file.open(path);
  if (!file) throw UsageError("--out: cannot write " + path);
  return file;
}

}  // namespace

std::vector<storage::RunRecord> fetch_whole_runs(const QueryOptions& query,
                                                 const ServerOptions& server) {
  std::vector<storage::RunRecord> out;
  const auto q = query.resolve();
  if (!server.configured() || query.local || !query.db.empty()) {
    storage::RunStore store(query.store_path());
    for (const auto& r : store.query(q)) out.push_back(*store.get(r.id));
    return out;
  }
  Remote remote(server);
  v1::QueryRunsRequest req = query_request(q);
  for (;;) {
    grpc::ClientContext ctx;
    remote.authorize(ctx);
    v1::QueryRunsResponse resp;
    auto status = remote.stub().QueryRuns(&ctx, req, &resp);
    if (!status.ok()) throw storage::StoreError("the server refused: " + status.error_message());
    for (const auto& s : resp.runs()) {
      grpc::ClientContext c2;
      remote.authorize(c2);
      v1::RunRef ref;
      ref.set_run_id(s.run_id());
      v1::RunResult run;
      status = remote.stub().GetRun(&c2, ref, &run);
      if (!status.ok()) throw storage::StoreError("the server refused: " + status.error_message());
      auto rec = wire::run_record_from_report(nlohmann::ordered_json::parse(run.report_json()),
                                                s.owner());
      rec.id = s.run_id();
      rec.created_at = s.created_at();
      out.push_back(std::move(rec));
    }
    if (resp.next_page_token().empty()) break;
    req.set_page_token(resp.next_page_token());
  }
  return out;
}

int export_command(const std::vector<storage::RunRecord>& runs, const ExportOptions& o) {
  if (o.format != "csv" && o.format != "json") {
    throw UsageError("--format: '" + o.format + "' is not csv or json");
  }
  if (o.what != "runs" && o.what != "blocks" && o.what != "profiles" && o.what != "crossings") {
    throw UsageError("--what: '" + o.what + "' is not runs, blocks, profiles or crossings");
  }
  std::ofstream file;
  std::ostream& out = open_out(o.out, file);
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  const bool csv = o.format == "csv";
  auto emit = [&](const std::vector<std::pair<const char*, std::string>>& fields) {
    if (csv) {
      for (std::size_t i = 0; i < fields.size(); ++i) out << (i ? "," : "") << fields[i].second;
      out << "\n";
      return;
    }
    nlohmann::ordered_json row;
    for (const auto& [k, v] : fields) {
      row[k] = v.empty() ? nlohmann::ordered_json(nullptr)
                         : (v.find_first_not_of("-0123456789.e+") == std::string::npos
                                ? nlohmann::ordered_json::parse(v)
                                : nlohmann::ordered_json(v));
    }
    rows.push_back(row);
  };
  auto header = [&](const char* h) {
    if (csv) out << h << "\n";
  };
  if (o.what == "runs") {
    header(
        "run_id,beta_deg,orifice_radius_cm,gap_over_d,wall_friction,width_cm,bead_count,seed,"
        "flow_rate_beads_per_s,flow_rate_std_beads_per_s,a,b,phi_c,v_c_cm_s,state,created_at");
    for (const auto& r : runs) {
      emit({{"run_id", std::to_string(r.id)},
            {"beta_deg", num(r.beta_deg)},
            {"orifice_radius_cm", num(r.orifice_radius_cm)},
            {"gap_over_d", num(r.gap_over_d)},
            {"wall_friction", num(r.wall_friction)},
            {"width_cm", num(r.width_cm)},
            {"bead_count", std::to_string(r.bead_count)},
            {"seed", std::to_string(r.seed)},
            {"flow_rate_beads_per_s", num(r.flow_rate_beads_per_s)},
            {"flow_rate_std_beads_per_s", num(r.flow_rate_std_beads_per_s)},
            {"a", num(r.a)},
            {"b", num(r.b)},
            {"phi_c", num(r.phi_c)},
            {"v_c_cm_s", num(r.v_c_cm_s)},
            {"state", r.state},
            {"created_at", r.created_at}});
    }
  } else if (o.what == "blocks") {
    header("run_id,block,t_start_s,t_end_s,rate_beads_per_s");
    for (const auto& r : runs) {
      for (const auto& b : r.blocks) {
        emit({{"run_id", std::to_string(r.id)},
              {"block", std::to_string(b.index)},
              {"t_start_s", num(b.t_start_s)},
              {"t_end_s", num(b.t_end_s)},
              {"rate_beads_per_s", num(b.rate_beads_per_s)}});
      }
    }
  } else if (o.what == "profiles") {
    header("run_id,bin,x_over_r,x_cm,phi,vz_cm_s,vx_cm_s,count");
    for (const auto& r : runs) {
      for (std::size_t k = 0; k < r.profile.size(); ++k) {
        const auto& p = r.profile[k];
        emit({{"run_id", std::to_string(r.id)},
              {"bin", std::to_string(k)},
              {"x_over_r", num(p.x_over_r)},
              {"x_cm", num(p.x_cm)},
              {"phi", num(p.phi)},
              {"vz_cm_s", num(p.vz_cm_s)},
              {"vx_cm_s", num(p.vx_cm_s)},
              {"count", std::to_string(p.count)}});
      }
    }
  } else {
    header("run_id,t_s,x_cm,vx_cm_s,vz_cm_s");
    for (const auto& r : runs) {
      const auto j = nlohmann::json::parse(r.result_json, nullptr, false);
      if (j.is_discarded() || !j.contains("crossings")) continue;
      const auto& c = j["crossings"];
      for (std::size_t k = 0; k < c["t_s"].size(); ++k) {
        emit({{"run_id", std::to_string(r.id)},
              {"t_s", num(c["t_s"][k].get<double>())},
              {"x_cm", num(c["x_cm"][k].get<double>())},
              {"vx_cm_s", num(c["vx_cm_s"][k].get<double>())},
              {"vz_cm_s", num(c["vz_cm_s"][k].get<double>())}});
      }
    }
  }
  if (!csv) out << rows.dump(2) << "\n";
  if (!o.out.empty()) {
    std::fprintf(stderr, "wrote %zu runs' %s to %s\n", runs.size(), o.what.c_str(), o.out.c_str());
  }
  return 0;
}

int fit_command(const std::vector<storage::RunRecord>& runs, bool json) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& [key, group] : group_runs(runs)) {
    const auto [beta, gap, mu] = key;
    std::string error;
    std::vector<const storage::RunRecord*> used;
    const auto fit = group_fit(group, &error, &used);
    if (json) {
      nlohmann::ordered_json g = {{"beta_deg", beta}, {"gap_over_d", gap}, {"wall_friction", mu}};
      auto v = [](const std::optional<measure::FitValue>& f) {
        return f ? nlohmann::ordered_json{{"value", f->value}, {"error", f->error}}
                 : nlohmann::ordered_json(nullptr);
      };
      if (fit) {
        g["gamma"] = v(fit->gamma);
        g["phi_inf"] = v(fit->phi_inf);
        g["alpha1"] = v(fit->alpha1);
        g["alpha2_cm"] = v(fit->alpha2_cm);
        g["beverloo_c_beads_per_s_cm1_5"] = v(fit->beverloo_c);
        g["beverloo_k"] = v(fit->beverloo_k);
        g["pearson_r"] = fit->pearson_r;
        g["errors"] = fit->errors;
        nlohmann::ordered_json rows = nlohmann::ordered_json::array();
        const bool predicted = !fit->predicted_beads_per_s.empty();
        for (std::size_t i = 0; i < used.size(); ++i) {
          rows.push_back({{"run_id", used[i]->id},
                          {"orifice_radius_cm", used[i]->orifice_radius_cm},
                          {"measured_beads_per_s", *used[i]->flow_rate_beads_per_s},
                          {"predicted_beads_per_s",
                           predicted ? nlohmann::ordered_json(fit->predicted_beads_per_s[i])
                                     : nlohmann::ordered_json(nullptr)},
                          {"ratio", predicted ? nlohmann::ordered_json(fit->ratio[i])
                                              : nlohmann::ordered_json(nullptr)}});
        }
        g["runs"] = rows;
      } else {
        g["error"] = error;
      }
      out.push_back(g);
      continue;
    }
    std::printf("beta = %g deg, gap = %.3g d, mu_w = %g: %zu runs, R = %g .. %g cm\n", beta, gap,
                mu, group.size(), group.front()->orifice_radius_cm,
                group.back()->orifice_radius_cm);
    if (!fit) {
      std::printf("  not fitted: %s\n\n", error.c_str());
      continue;
    }
    auto show = [](const char* name, const std::optional<measure::FitValue>& f, const char* unit) {
      if (f) std::printf("  %-9s = %.4g +- %.2g%s\n", name, f->value, f->error, unit);
    };
    show("gamma", fit->gamma, "       (v_c = sqrt(2 gamma g R))");
    show("phi_inf", fit->phi_inf, "       (phi_c = phi_inf (1 - alpha1 exp(-R/alpha2)))");
    show("alpha1", fit->alpha1, "");
    show("alpha2", fit->alpha2_cm, " cm");
    show("Beverloo C", fit->beverloo_c, " beads/(s cm^1.5)  (Q = C (D - k d)^1.5)");
    show("Beverloo k", fit->beverloo_k, "");
    for (const auto& e : fit->errors) std::printf("  not fitted: %s\n", e.c_str());
    if (fit->predicted_beads_per_s.empty()) {
      std::printf("\n");
      continue;
    }
    std::printf("  %8s %14s %14s %7s   (law: a = %.3f, b = %.3f; Pearson r = %.4f)\n", "R (cm)",
                "Q measured", "Q predicted", "ratio", fit->mean_a, fit->mean_b, fit->pearson_r);
    for (std::size_t i = 0; i < fit->predicted_beads_per_s.size(); ++i) {
      std::printf("  %8.3f %14.0f %14.0f %7.3f\n", group[i]->orifice_radius_cm,
                  *group[i]->flow_rate_beads_per_s, fit->predicted_beads_per_s[i], fit->ratio[i]);
    }
    std::printf("\n");
  }
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}

namespace {

// Runs gnuplot on a script; the data files sit beside it in a temporary folder.
int run_gnuplot(const std::filesystem::path& dir, const std::string& script) {
  const auto path = dir / "plot.gp";
  std::ofstream(path) << script;
  const std::string command = "gnuplot " + path.string() + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw UsageError("cannot run gnuplot (install the Debian package gnuplot-nox)");
  std::string output;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) output += buf;
  const int raw = pclose(pipe);
  if (!WIFEXITED(raw) || WEXITSTATUS(raw) != 0) {
    std::fprintf(stderr, "siloflow plot: gnuplot failed%s%s\n", output.empty() ? "" : ": ",
                 output.c_str());
    return 1;
  }
  return 0;
}

std::string quoted(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

constexpr const char* kHead =
    "set terminal pngcairo size 1100,750 font 'DejaVu Sans,12' enhanced\n"
    "set grid lc rgb '#dddddd'\nset key top left box opaque\n";

}  // namespace

int plot_command(const std::vector<storage::RunRecord>& runs, const PlotOptions& o) {
  static const std::vector<std::string> kinds = {"flow-rate", "profiles", "centre", "wall-friction",
                                                 "fluctuations"};
  if (std::find(kinds.begin(), kinds.end(), o.kind) == kinds.end()) {
    throw UsageError("'" + o.kind +
                     "' is not a plot (flow-rate, profiles, centre, wall-friction, fluctuations)");
  }
  if (o.out.empty()) throw UsageError("--out: give the PNG file to write, e.g. --out q.png");
  if (runs.empty()) throw UsageError("no runs match the filters; nothing to plot");
  char tmpl[] = "/tmp/siloflow-plot-XXXXXX";
  const std::filesystem::path dir = mkdtemp(tmpl);
  std::ostringstream gp;
  gp << kHead << "set output " << quoted(o.out) << "\n";
  const auto groups = group_runs(runs);
  const double g = 981.0;

  if (o.kind == "flow-rate" || o.kind == "centre") {
    std::vector<std::string> series;
    int index = 0;
    for (const auto& [key, group] : groups) {
      const auto [beta, gap, mu] = key;
      const auto data = dir / ("g" + std::to_string(index) + ".dat");
      std::ofstream f(data);
      for (const auto* r : group) {
        f << r->orifice_radius_cm << " " << r->flow_rate_beads_per_s.value_or(NAN) << " "
          << r->flow_rate_std_beads_per_s.value_or(0) << " " << r->v_c_cm_s.value_or(NAN) << " "
          << r->phi_c.value_or(NAN) << "\n";
      }
      std::string error;
      const auto fit = group_fit(group, &error);
      char label[128];
      std::snprintf(label, sizeof label,
                    "{/Symbol b} = %g°, {/Symbol e} = %.3gd, {/Symbol m}_w = %g", beta, gap, mu);
      const int color = index + 1;
      if (o.kind == "flow-rate") {
        series.push_back(quoted(data) + " using 1:2:3 with yerrorbars pt 7 lc " +
                         std::to_string(color) + " title '" + label + "'");
        if (fit && fit->gamma && fit->phi_inf) {
          // The law of docs/model.md with this group's γ, φ_∞, a and b.
          const double d = bead_diameter(*group.front());
          char law[256];
          std::snprintf(law, sizeof law,
                        "sqrt(2)*%.10g*sqrt(%.10g*%g)*%.10g*x**1.5/(pi*%.10g**2/4)",
                        std::beta(0.5, 1.0 + fit->mean_a + fit->mean_b), fit->gamma->value, g,
                        fit->phi_inf->value, d);
          series.push_back(std::string(law) + " with lines dt 2 lc " + std::to_string(color) +
                           " title 'law, {/Symbol g} = " +
                           num(std::round(fit->gamma->value * 1000) / 1000) + "'");
        }
      } else {
        series.push_back(quoted(data) + " using 1:4 axes x1y1 with points pt 7 lc " +
                         std::to_string(color) + " title 'v_c, " + label + "'");
        series.push_back(quoted(data) + " using 1:5 axes x1y2 with points pt 5 lc " +
                         std::to_string(color) + " title '{/Symbol f}_c'");
        if (fit && fit->gamma) {
          series.push_back("sqrt(2*" + num(fit->gamma->value) + "*" + num(g) +
                           "*x) axes x1y1 with lines lc " + std::to_string(color) +
                           " title 'sqrt(2{/Symbol g}gR)'");
        }
        if (fit && fit->phi_inf) {
          series.push_back(
              num(fit->phi_inf->value) + "*(1-" + num(fit->alpha1->value) + "*exp(-x/" +
              num(fit->alpha2_cm->value) + ")) axes x1y2 with lines dt 2 lc " +
              std::to_string(color) +
              " title '{/Symbol f}_{/Symbol \\245}(1-{/Symbol a}_1e^{-R/{/Symbol a}_2})'");
        }
      }
      ++index;
    }
    gp << "set xlabel 'orifice radius R (cm)'\n";
    if (o.kind == "flow-rate") {
      gp << "set title 'Flow rate against orifice radius'\nset ylabel 'Q (beads/s)'\n"
            "set xrange [0:*]\nset yrange [0:*]\n";
    } else {
      gp << "set title 'Centre velocity and solid fraction against R'\n"
            "set ylabel 'v_c (cm/s)'\nset y2label '{/Symbol f}_c'\nset ytics nomirror\n"
            "set y2tics\nset xrange [0:*]\nset yrange [0:*]\nset y2range [0:1]\n"
            "set key bottom right\n";
    }
    gp << "plot ";
    for (std::size_t i = 0; i < series.size(); ++i) gp << (i ? ", \\\n     " : "") << series[i];
    gp << "\n";
  } else if (o.kind == "wall-friction") {
    // One line per (ε, R): the paper's figure holds R fixed and varies μ_w for each ε.
    std::map<std::pair<double, double>, std::vector<const storage::RunRecord*>> by_gap;
    for (const auto& r : runs) {
      by_gap[{std::round(r.gap_over_d * 1e6) / 1e6, std::round(r.orifice_radius_cm * 1e6) / 1e6}]
          .push_back(&r);
    }
    gp << "set title 'Flow rate against bead-plate friction'\nset xlabel '{/Symbol m}_w'\n"
          "set ylabel 'Q (beads/s)'\nset key top right\nplot ";
    int index = 0;
    for (auto& [gap, list] : by_gap) {
      std::sort(list.begin(), list.end(),
                [](auto* a, auto* b) { return a->wall_friction < b->wall_friction; });
      const auto data = dir / ("w" + std::to_string(index) + ".dat");
      std::ofstream f(data);
      for (const auto* r : list) {
        f << r->wall_friction << " " << r->flow_rate_beads_per_s.value_or(NAN) << " "
          << r->flow_rate_std_beads_per_s.value_or(0) << "\n";
      }
      gp << (index ? ", \\\n     " : "") << quoted(data)
         << " using 1:2:3 with yerrorlines pt 7 title '{/Symbol e} = " << num(gap.first)
         << "d, R = " << num(gap.second) << " cm'";
      ++index;
    }
    gp << "\n";
  } else {
    // profiles and fluctuations: each run on its own, from its report.
    std::vector<std::string> series, series2;
    int index = 0;
    for (const auto& r : runs) {
      const auto j = nlohmann::json::parse(r.result_json, nullptr, false);
      if (j.is_discarded() || !j.contains("profiles")) continue;
      const auto& p = j["profiles"];
      const auto data = dir / ("p" + std::to_string(index) + ".dat");
      std::ofstream f(data);
      if (o.kind == "profiles") {
        for (std::size_t k = 0; k < p["x_over_r"].size(); ++k) {
          // A bin no bead crossed has no velocity: NaN leaves it out of the plot.
          const bool crossed = p["counts"][k].get<int>() > 0;
          f << p["x_over_r"][k].get<double>() << " " << p["phi"][k].get<double>() << " "
            << (crossed ? -p["vz_cm_s"][k].get<double>() : NAN) << "\n";
        }
        const int c = index + 1;
        char label[96];
        std::snprintf(label, sizeof label, "run %lld, R = %g cm", static_cast<long long>(r.id),
                      r.orifice_radius_cm);
        series.push_back(quoted(data) + " using 1:2 with points pt 7 lc " + std::to_string(c) +
                         " title '" + label + "'");
        series2.push_back(quoted(data) + " using 1:3 with points pt 7 lc " + std::to_string(c) +
                          " title '" + label + "'");
        if (r.phi_c && r.b) {
          series.push_back(num(*r.phi_c) + "*(1-x**2)**" + num(*r.b) + " with lines lc " +
                           std::to_string(c) + " notitle");
        }
        if (r.v_c_cm_s && r.a) {
          series2.push_back(num(*r.v_c_cm_s) + "*(1-x**2)**" + num(*r.a) + " with lines lc " +
                            std::to_string(c) + " notitle");
        }
      } else {
        if (!r.v_c_cm_s || !r.a || !j.contains("crossings")) continue;
        const auto& c = j["crossings"];
        const double radius = r.orifice_radius_cm;
        // δv about the mean field, as the fluctuation statistics define it.
        std::vector<double> vx_mean(p["x_cm"].size(), 0.0);
        for (std::size_t k = 0; k < vx_mean.size(); ++k) vx_mean[k] = p["vx_cm_s"][k].get<double>();
        const double width = 2.0 * radius / static_cast<double>(vx_mean.size());
        for (std::size_t k = 0; k < c["x_cm"].size(); ++k) {
          const double x = c["x_cm"][k].get<double>();
          const double u = 1.0 - (x / radius) * (x / radius);
          if (u <= 0) continue;
          const auto bin =
              std::min(vx_mean.size() - 1, static_cast<std::size_t>((x + radius) / width));
          f << c["vx_cm_s"][k].get<double>() - vx_mean[bin] << " "
            << -c["vz_cm_s"][k].get<double>() - *r.v_c_cm_s * std::pow(u, *r.a) << "\n";
        }
        series.push_back(quoted(data) + " using 1:2 with points pt 7 ps 0.4 lc " +
                         std::to_string(index + 1) + " title 'run " + std::to_string(r.id) + "'");
        series2.push_back(quoted(data) + " using (bin($2)):(1.0) smooth frequency with boxes lc " +
                          std::to_string(index + 1) + " title 'run " + std::to_string(r.id) + "'");
      }
      ++index;
    }
    if (series.empty()) throw UsageError("none of the selected runs has profiles to plot");
    gp << "set multiplot layout 1,2\n";
    if (o.kind == "profiles") {
      gp << "set title 'Solid fraction at the exit'\nset xlabel 'x/R'\n"
            "set ylabel '{/Symbol f}'\nset xrange [-1:1]\nset yrange [0:*]\n";
    } else {
      gp << "set title 'Velocity fluctuations at the exit'\nset xlabel '{/Symbol d}v_x (cm/s)'\n"
            "set ylabel '{/Symbol d}v_z (cm/s)'\nset size ratio -1\n";
    }
    gp << "plot ";
    for (std::size_t i = 0; i < series.size(); ++i) gp << (i ? ", \\\n     " : "") << series[i];
    gp << "\n";
    if (o.kind == "profiles") {
      gp << "set title 'Downward velocity at the exit'\nset ylabel '-v_z (cm/s)'\n";
    } else {
      gp << "set size noratio\nset title 'Histogram of {/Symbol d}v_z'\n"
            "set xlabel '{/Symbol d}v_z (cm/s)'\nset ylabel 'crossings'\n"
            "binwidth = 1.0\nbin(x) = binwidth * floor(x / binwidth) + binwidth / 2\n"
            "set style fill transparent solid 0.5\nset boxwidth binwidth\n";
    }
    gp << "plot ";
    for (std::size_t i = 0; i < series2.size(); ++i) {
      gp << (i ? ", \\\n     " : "") << series2[i];
    }
    gp << "\nunset multiplot\n";
  }
  const int rc = run_gnuplot(dir, gp.str());
  std::filesystem::remove_all(dir);
  if (rc == 0) std::fprintf(stderr, "wrote %s\n", o.out.c_str());
  return rc;
}

}  // namespace siloflow::cli
