// `siloflow plot`: PNG figures with gnuplot. Each kind writes its data files and a script into a
// temporary folder; the curves of the fits are sampled from the same analysis code as `fit`
// (wire/cross_run_analysis.h), so the figure and the numbers cannot disagree.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "client/analysis_commands.h"
#include "client/units.h"
#include "core/dem/material.h"
#include "storage/run_columns.h"
#include "wire/cross_run_analysis.h"
#include "wire/run_report.h"

namespace siloflow::cli {
namespace {

namespace fs = std::filesystem;

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

// Runs gnuplot on a script; the data files sit beside it in the same folder.
int run_gnuplot(const fs::path& dir, const std::string& script) {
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

std::string joined(const std::vector<std::string>& series) {
  std::string out = "plot ";
  for (std::size_t i = 0; i < series.size(); ++i) out += (i ? ", \\\n     " : "") + series[i];
  return out + "\n";
}

std::string group_label(const v1::FitGroup& g) {
  char label[128];
  std::snprintf(label, sizeof label, "{/Symbol b} = %g°, {/Symbol e} = %.3gd, {/Symbol m}_w = %g",
                g.hopper_angle_deg(), g.gap_over_d(), g.plate_friction());
  return label;
}

struct Figure {
  fs::path dir;
  std::map<std::int64_t, const v1::RunSummary*> by_id;
  fs::path data(const std::string& name) const { return dir / (name + ".dat"); }
};

// Q(R) per group, with the flow-rate law of its cross-run fit sampled as a curve.
std::string flow_rate_plot(const Figure& f, const v1::FitResponse& fits) {
  std::vector<std::string> series;
  int index = 0;
  for (const auto& g : fits.groups()) {
    const int color = ++index;
    const auto points = f.data("q" + std::to_string(index));
    std::ofstream out(points);
    double r_max = 0;
    for (auto id : g.run_ids()) {
      const auto* r = f.by_id.at(id);
      if (!r->has_flow_rate_mean_beads_per_s()) continue;
      out << r->orifice_radius_cm() << " " << r->flow_rate_mean_beads_per_s() << " "
          << r->flow_rate_std_beads_per_s() << "\n";
      r_max = std::max(r_max, r->orifice_radius_cm());
    }
    series.push_back(quoted(points) + " using 1:2:3 with yerrorbars pt 7 lc " +
                     std::to_string(color) + " title '" + group_label(g) + "'");
    if (!g.has_gamma() || !g.has_phi_inf()) continue;
    const auto law = f.data("law" + std::to_string(index));
    std::ofstream curve(law);
    for (int k = 0; k <= 100; ++k) {
      const double radius = 1.1 * r_max * k / 100.0;
      curve << radius << " " << wire::flow_rate_law_beads_per_s(g, radius) << "\n";
    }
    series.push_back(quoted(law) + " using 1:2 with lines dt 2 lc " + std::to_string(color) +
                     " title 'law, {/Symbol g} = " +
                     storage::number_text(std::round(g.gamma().value() * 1000) / 1000) + "'");
  }
  return "set title 'Flow rate against orifice radius'\nset xlabel 'orifice radius R (cm)'\n"
         "set ylabel 'Q (beads/s)'\nset xrange [0:*]\nset yrange [0:*]\n"
         "set offsets 0, graph 0.05, graph 0.05, 0\n" +  // no point on the frame

         joined(series);
}

// v_c(R) and φ_c(R) per group, with sqrt(2 γ g R) and φ_∞ (1 − α₁ e^{−R/α₂}) from the fits.
std::string centre_plot(const Figure& f, const v1::FitResponse& fits) {
  std::vector<std::string> series;
  int index = 0;
  for (const auto& g : fits.groups()) {
    const int color = ++index;
    const std::string c = std::to_string(color);
    const auto points = f.data("c" + std::to_string(index));
    std::ofstream out(points);
    for (auto id : g.run_ids()) {
      const auto* r = f.by_id.at(id);
      out << r->orifice_radius_cm() << " " << (r->has_v_c_cm_s() ? r->v_c_cm_s() : NAN) << " "
          << (r->has_phi_c() ? r->phi_c() : NAN) << "\n";
    }
    series.push_back(quoted(points) + " using 1:2 axes x1y1 with points pt 7 lc " + c +
                     " title 'v_c, " + group_label(g) + "'");
    series.push_back(quoted(points) + " using 1:3 axes x1y2 with points pt 5 lc " + c +
                     " title '{/Symbol f}_c'");
    if (g.has_gamma()) {
      series.push_back("sqrt(2*" + storage::number_text(g.gamma().value()) + "*" +
                       storage::number_text(dem::kGravity_cm_s2) + "*x) axes x1y1 with lines lc " +
                       c + " title 'sqrt(2{/Symbol g}gR)'");
    }
    if (g.has_phi_inf() && g.has_alpha1() && g.has_alpha2_cm()) {
      series.push_back(storage::number_text(g.phi_inf().value()) + "*(1-" +
                       storage::number_text(g.alpha1().value()) + "*exp(-x/" +
                       storage::number_text(g.alpha2_cm().value()) +
                       ")) axes x1y2 with lines dt 2 lc " + c +
                       " title '{/Symbol f}_{/Symbol \\245}(1-{/Symbol a}_1e^{-R/{/Symbol a}_2})'");
    }
  }
  return "set title 'Centre velocity and solid fraction against R'\n"
         "set xlabel 'orifice radius R (cm)'\nset ylabel 'v_c (cm/s)'\nset y2label '{/Symbol "
         "f}_c'\n"
         "set ytics nomirror\nset y2tics\nset xrange [0:*]\nset yrange [0:*]\nset y2range [0:1]\n"
         "set offsets 0, graph 0.05, graph 0.05, 0\n"
         "set key bottom right\n" +
         joined(series);
}

// Q(μ_w), one line per (ε, R): the paper's figure holds R fixed and varies μ_w for each ε.
std::string wall_friction_plot(const Figure& f, const std::vector<v1::RunSummary>& runs) {
  std::map<std::pair<double, double>, std::vector<const v1::RunSummary*>> lines;
  for (const auto& r : runs) {
    lines[{std::round(r.gap_over_d() * 1e6) / 1e6, std::round(r.orifice_radius_cm() * 1e6) / 1e6}]
        .push_back(&r);
  }
  std::vector<std::string> series;
  int index = 0;
  for (auto& [key, list] : lines) {
    std::sort(list.begin(), list.end(),
              [](auto* a, auto* b) { return a->plate_friction() < b->plate_friction(); });
    const auto data = f.data("w" + std::to_string(++index));
    std::ofstream out(data);
    for (const auto* r : list) {
      out << r->plate_friction() << " "
          << (r->has_flow_rate_mean_beads_per_s() ? r->flow_rate_mean_beads_per_s() : NAN) << " "
          << r->flow_rate_std_beads_per_s() << "\n";
    }
    series.push_back(quoted(data) + " using 1:2:3 with yerrorlines pt 7 title '{/Symbol e} = " +
                     storage::number_text(key.first) +
                     "d, R = " + storage::number_text(key.second) + " cm'");
  }
  return "set title 'Flow rate against bead-plate friction'\nset xlabel '{/Symbol m}_w'\n"
         "set ylabel 'Q (beads/s)'\nset key top right\n" +
         joined(series);
}

// φ(x/R) and −v_z(x/R) per run, with the run's fitted profiles. The keys go below the panels,
// where they hide no data.
std::string profiles_plot(const Figure& f, const std::vector<v1::RunResult>& runs) {
  std::vector<std::string> phi, vz;
  int index = 0;
  for (const auto& run : runs) {
    const auto& p = run.report().profiles();
    const auto& s = run.summary();
    if (p.x_over_r_size() == 0) continue;
    const auto data = f.data("p" + std::to_string(++index));
    std::ofstream out(data);
    for (int k = 0; k < p.x_over_r_size(); ++k) {
      // A bin no bead crossed has no velocity: NaN leaves it out of the plot.
      out << p.x_over_r(k) << " " << p.phi(k) << " " << (p.counts(k) > 0 ? -p.vz_cm_s(k) : NAN)
          << "\n";
    }
    const std::string c = std::to_string(index);
    // Every parameter: the runs of one figure differ in any of them (Fig. 8's in ε).
    char label[160];
    std::snprintf(label, sizeof label,
                  "run %lld: R = %g cm, {/Symbol b} = %g°, {/Symbol e} = %gd, {/Symbol m}_w = %g",
                  static_cast<long long>(s.run_id()), s.orifice_radius_cm(), s.hopper_angle_deg(),
                  s.gap_over_d(), s.plate_friction());
    phi.push_back(quoted(data) + " using 1:2 with points pt 7 lc " + c + " title '" + label + "'");
    vz.push_back(quoted(data) + " using 1:3 with points pt 7 lc " + c + " title '" + label + "'");
    if (s.has_phi_c() && s.has_b()) {
      phi.push_back(storage::number_text(s.phi_c()) + "*(1-x**2)**" + storage::number_text(s.b()) +
                    " with lines lc " + c + " notitle");
    }
    if (s.has_v_c_cm_s() && s.has_a()) {
      vz.push_back(storage::number_text(s.v_c_cm_s()) + "*(1-x**2)**" +
                   storage::number_text(s.a()) + " with lines lc " + c + " notitle");
    }
  }
  if (phi.empty()) throw UsageError("none of the selected runs has profiles to plot");
  return "set multiplot layout 1,2\nset key below nobox noopaque\nset title 'Solid fraction at the "
         "exit'\n"
         "set xlabel 'x/R'\nset ylabel '{/Symbol f}'\nset xrange [-1:1]\nset yrange [0:*]\n" +
         joined(phi) + "set title 'Downward velocity at the exit'\nset ylabel '-v_z (cm/s)'\n" +
         joined(vz) + "unset multiplot\n";
}

// δv_x against δv_z per run, and the histogram of δv_z, about the run's mean field (the fitted
// v_z profile; the binned v_x), as the fluctuation statistics define them.
std::string fluctuations_plot(const Figure& f, const std::vector<v1::RunResult>& runs) {
  std::vector<std::string> scatter, histogram;
  int index = 0;
  for (const auto& run : runs) {
    const auto& s = run.summary();
    const auto deviations = wire::velocity_deviations(run);
    if (deviations.empty()) continue;
    const auto data = f.data("f" + std::to_string(++index));
    std::ofstream out(data);
    for (const auto& d : deviations) out << d.dvx_cm_s << " " << d.dvz_cm_s << "\n";
    const std::string col = std::to_string(index),
                      title = " title 'run " + std::to_string(s.run_id()) + "'";
    scatter.push_back(quoted(data) + " using 1:2 with points pt 7 ps 0.4 lc " + col + title);
    histogram.push_back(quoted(data) + " using (bin($2)):(1.0) smooth frequency with boxes lc " +
                        col + title);
  }
  if (scatter.empty()) throw UsageError("none of the selected runs has crossings and a v_z fit");
  return "set multiplot layout 1,2\nset title 'Velocity fluctuations at the exit'\n"
         "set xlabel '{/Symbol d}v_x (cm/s)'\nset ylabel '{/Symbol d}v_z (cm/s)'\n"
         "set size ratio -1\n" +
         joined(scatter) +
         "set size noratio\nset title 'Histogram of {/Symbol d}v_z'\n"
         "set xlabel '{/Symbol d}v_z (cm/s)'\nset ylabel 'crossings'\n"
         "binwidth = 1.0\nbin(x) = binwidth * floor(x / binwidth) + binwidth / 2\n"
         "set style fill transparent solid 0.5\nset boxwidth binwidth\n" +
         joined(histogram) + "unset multiplot\n";
}

constexpr const char* kHead =
    "set terminal pngcairo size 1100,750 font 'DejaVu Sans,12' enhanced\n"
    "set grid lc rgb '#dddddd'\nset key top left box opaque\n";

}  // namespace

int plot_command(RunSource& source, const QueryOptions& query, const PlotOptions& o) {
  static const std::vector<std::string> kinds = {"flow-rate", "profiles", "centre", "wall-friction",
                                                 "fluctuations"};
  if (std::find(kinds.begin(), kinds.end(), o.kind) == kinds.end()) {
    throw UsageError("'" + o.kind +
                     "' is not a plot (flow-rate, profiles, centre, wall-friction, fluctuations)");
  }
  if (o.out.empty()) throw UsageError("--out: give the PNG file to write, e.g. --out q.png");
  const auto selection = query.resolve();
  const auto runs = source.runs(selection);
  if (runs.empty()) throw UsageError("no runs match the filters; nothing to plot");
  char tmpl[] = "/tmp/siloflow-plot-XXXXXX";
  Figure f{mkdtemp(tmpl), {}};
  for (const auto& r : runs) f.by_id[r.run_id()] = &r;
  std::string body;
  if (o.kind == "flow-rate") body = flow_rate_plot(f, source.fit(selection));
  if (o.kind == "centre") body = centre_plot(f, source.fit(selection));
  if (o.kind == "wall-friction") body = wall_friction_plot(f, runs);
  if (o.kind == "profiles") body = profiles_plot(f, whole_runs_of(source, runs));
  if (o.kind == "fluctuations") body = fluctuations_plot(f, whole_runs_of(source, runs));
  const int rc = run_gnuplot(
      f.dir, std::string(kHead) + "set output " + quoted(fs::path(o.out)) + "\n" + body);
  fs::remove_all(f.dir);
  if (rc == 0) std::fprintf(stderr, "wrote %s\n", o.out.c_str());
  return rc;
}

}  // namespace siloflow::cli
