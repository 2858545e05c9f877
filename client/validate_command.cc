#include "client/validate_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "client/analysis_commands.h"
#include "client/job_counts_display.h"
#include "client/progress_display.h"
#include "client/remote.h"
#include "client/run_command.h"
#include "client/run_source.h"
#include "client/units.h"
#include "client/validate_claims.h"
#include "client/validate_plan.h"
#include "core/measure/flow_rate_drift.h"
#include "core/measure/flow_rate_error.h"
#include "core/protocol/discharge.h"
#include "storage/job_state.h"
#include "storage/run_store.h"
#include "wire/cross_run_analysis.h"
#include "wire/job_key.h"
#include "wire/run_report.h"
#include "wire/spec_convert.h"

namespace siloflow::cli {
namespace {

namespace fs = std::filesystem;

// The runs of one figure, already read: the plot code draws exactly them, whatever else the store
// holds, and reads nothing again. draw_figures makes the selection, so the plot asks for all.
class FigureRuns : public RunSource {
 public:
  explicit FigureRuns(std::vector<v1::RunResult> runs) : runs_(std::move(runs)) {}
  std::vector<v1::RunSummary> runs(const v1::QueryRunsRequest&) override {
    std::vector<v1::RunSummary> out;
    for (const auto& r : runs_) out.push_back(r.summary());
    return out;
  }
  std::optional<v1::RunResult> run(std::int64_t id) override {
    for (const auto& r : runs_) {
      if (r.summary().run_id() == id) return r;
    }
    return std::nullopt;
  }
  v1::FitResponse fit(const v1::QueryRunsRequest& q) override { return wire::fit_runs(runs(q)); }
  std::string where() const override { return "the validation's runs"; }

 private:
  std::vector<v1::RunResult> runs_;
};

// Each point's run (nullopt: it failed, or with --report-only was not run), by study, and how
// they were had.
struct PointRuns {
  std::map<std::string, std::vector<std::optional<std::int64_t>>> ids;
  int reused = 0, run = 0, failed = 0, not_run = 0;
  std::string where;  // "the store FILE" or "siloflowd at HOST:PORT"
  // What a point without a run is, in the runs tables: with --report-only a point whose
  // simulation failed before is not in the store either.
  const char* missing_run_text = "the simulation failed";
};

std::string count_of(std::size_t done, std::size_t total, const std::string& study) {
  return "point " + std::to_string(done) + "/" + std::to_string(total) + " (" + study + ")";
}

std::size_t point_count(const ValidationPlan& plan) {
  std::size_t n = 0;
  for (const auto& s : plan.studies) n += s.points.size();
  return n;
}

// Here, into a local store: a stored run of the same work is taken, the others simulated in turn.
PointRuns run_here(const ValidationPlan& plan, const ValidateOptions& o, const std::string& db) {
  std::unique_ptr<storage::RunStore> store;
  try {
    store = std::make_unique<storage::RunStore>(db);
  } catch (const std::exception& e) {
    throw UsageError(std::string("--db: ") + e.what());
  }
  PointRuns out;
  out.where = "the store " + store->path();
  if (o.report_only) out.missing_run_text = "no run in the store yet";
  std::size_t done = 0;
  const std::size_t total = point_count(plan);
  for (const auto& study : plan.studies) {
    for (const auto& point : study.points) {
      const std::string where = count_of(++done, total, study.name);
      const protocol::DischargeSpec spec = point.options.resolve();
      const std::string key = wire::job_key(spec);
      if (const auto id = store->newest_run_with_key(key)) {
        ++out.reused;
        out.ids[study.name].push_back(id);
        continue;
      }
      if (o.report_only) {
        ++out.not_run;
        out.ids[study.name].push_back(std::nullopt);
        continue;
      }
      if (!o.quiet) std::fprintf(stderr, "validate: %s: %s\n", where.c_str(), point.label.c_str());
      ProgressDisplay progress(stderr, !o.quiet);
      try {
        const auto result = protocol::run_discharge(spec, o.threads, &progress);
        progress.finish();
        ++out.run;
        out.ids[study.name].push_back(
            store->insert(wire::to_run_report(spec, result), key, current_user()));
      } catch (const std::exception& e) {
        progress.finish();
        std::fprintf(stderr, "validate: %s failed: %s\n", point.label.c_str(), e.what());
        ++out.failed;
        out.ids[study.name].push_back(std::nullopt);
      }
    }
  }
  return out;
}

v1::Job get_job(Remote& remote, const std::string& id) {
  grpc::ClientContext ctx;
  remote.authorize(ctx);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  v1::JobRef ref;
  ref.set_job_id(id);
  v1::Job job;
  const auto status = remote.stub().Get(&ctx, ref, &job);
  if (!status.ok()) throw remote.error(status);
  return job;
}

// Through the lab's server: each point a job, labelled with its study (identical work already
// done or under way is the server's to share), followed until every one has ended. Interrupted,
// the jobs go on; a second validation finds them by their work.
PointRuns run_on_server(const ValidationPlan& plan, const ValidateOptions& o) {
  Remote remote(o.server);
  PointRuns out;
  out.where = "siloflowd at " + remote.address();
  std::vector<std::pair<std::string, std::string>> jobs;  // study, job id, in the plan's order
  std::set<std::string> distinct;                         // the job ids, once each
  for (const auto& study : plan.studies) {
    for (const auto& point : study.points) {
      v1::SubmitRequest req;
      req.set_request_id(new_request_id());
      *req.mutable_spec() = wire::to_job_spec(point.options.resolve(), 0);
      req.set_label("validate " + std::string(to_string(plan.scale)) + ": " + study.name + ", " +
                    point.label);
      grpc::ClientContext ctx;
      remote.authorize(ctx);
      v1::Job job;
      const auto status = remote.stub().Submit(&ctx, req, &job);
      if (!status.ok()) throw remote.error(status);
      // Counted as run now once per job: two points of the same work share one.
      const bool first = distinct.insert(job.job_id()).second;
      (job.state() == v1::JOB_STATE_SUCCEEDED || !first ? out.reused : out.run) += 1;
      jobs.emplace_back(study.name, job.job_id());
    }
  }
  if (!o.quiet) {
    std::fprintf(stderr,
                 "validate: %zu jobs on %s; interrupted, they go on there, and the same command "
                 "picks them up again\n",
                 distinct.size(), remote.address().c_str());
  }
  std::map<std::string, v1::Job> ended;
  // The points' jobs as `siloflow watch --sweep` shows a sweep's; stderr, as the local runs'.
  std::optional<JobCountsDisplay> display;
  if (!o.quiet) display.emplace(stderr, "validation on " + remote.address(), false);
  while (ended.size() < distinct.size()) {
    JobCounts counts;
    for (const auto& id : distinct) {
      if (!ended.count(id)) {
        const v1::Job job = get_job(remote, id);
        if (storage::is_terminal(job.state())) ended[id] = job;
        counts.add(job.state());
      } else {
        counts.add(ended[id].state());
      }
    }
    if (display) display->show(counts);
    if (ended.size() < distinct.size()) std::this_thread::sleep_for(std::chrono::seconds(2));
  }
  display.reset();
  for (const auto& [study, id] : jobs) {
    const v1::Job& job = ended[id];
    const bool stored = job.run_id() > 0;
    if (!stored) {
      std::fprintf(stderr, "validate: job %s ended %s: %s\n", id.c_str(),
                   storage::job_state_name(job.state()), job.message().c_str());
      ++out.failed;
    }
    out.ids[study].push_back(stored ? std::optional(job.run_id()) : std::nullopt);
  }
  return out;
}

struct FigureFile {
  std::string study, file, caption, problem;  // problem: why it was not drawn
};

struct FigureAsk {
  std::string study, kind, file, caption;
  std::optional<double> plate_friction;  // only the study's runs at this μ_w
};

std::vector<FigureFile> draw_figures(const ValidationData& data, const fs::path& dir) {
  const std::vector<FigureAsk> asks = {
      {"fig2b",
       "flow-rate",
       "fig2b-flow-rate.png",
       "Q(R) per β, Eq. 6 of the fit (bars: the blocks' σ)",
       {}},
      {"fig2b",
       "centre",
       "fig5-centre.png",
       "v_c(R) and φ_c(R) with Eqs. 4 and 5 (J_c = φ_c v_c: the runs table)",
       {}},
      {"fig6",
       "fluctuations",
       "fig6-fluctuations.png",
       "δv_x against δv_z, and the histogram of δv_z",
       {}},
      {"fig7",
       "wall-friction",
       "fig7-wall-friction.png",
       "Q against μ_w per ε (bars: the blocks' σ)",
       {}},
      {"fig7", "profiles", "fig8-profiles-mu0.png", "φ(x/R), v_z(x/R) at μ_w = 0", 0.0},
      {"fig7", "profiles", "fig8-profiles-mu0.4.png", "φ(x/R), v_z(x/R) at μ_w = 0.4", 0.4},
      {"fig7", "profiles", "fig8-profiles-mu0.8.png", "φ(x/R), v_z(x/R) at μ_w = 0.8", 0.8},
  };
  std::vector<FigureFile> out;
  for (const auto& a : asks) {
    FigureFile f{a.study, a.file, a.caption, ""};
    std::vector<v1::RunResult> runs;
    for (const auto& r : data.first_seed(a.study)) {
      const auto mu = a.plate_friction;
      if (!mu || same_parameter(r.summary().plate_friction(), *mu)) runs.push_back(r);
    }
    if (runs.empty()) {
      f.problem = "no run of the study";
    } else {
      FigureRuns source(std::move(runs));
      try {
        if (plot_command(source, {}, {a.kind, (dir / a.file).string()}) != 0)
          f.problem = "gnuplot failed (its message is above)";
      } catch (const std::exception& e) {
        f.problem = e.what();
      }
    }
    out.push_back(f);
  }
  return out;
}

// A table cell's text: a '|' of the text (|x/R|) would end the cell.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return text;
}

std::string optional_number(bool has, double v, const char* format) {
  if (!has) return "—";
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

// A run's drift between the halves of its blocks, in per cent; bold when it was not steady.
std::string drift_cell(const v1::RunResult& run) {
  const auto& s = run.summary();
  if (!s.has_flow_rate_drift()) return "—";
  char text[48];
  std::snprintf(text, sizeof text, "%+.1f ± %.1f", 100 * s.flow_rate_drift(),
                100 * s.flow_rate_drift_error());
  return s.steady_flow() ? text : std::string("**") + text + "**";
}

// Every run of the validation once (two studies may share a run), in the studies' order.
std::vector<const v1::RunResult*> distinct_runs(const ValidationData& data) {
  std::set<std::int64_t> seen;
  std::vector<const v1::RunResult*> out;
  for (const auto& [study, runs] : data.runs) {
    for (const auto& r : runs) {
      if (seen.insert(r.summary().run_id()).second) out.push_back(&r);
    }
  }
  return out;
}

// The runs still speeding up or slowing down during their blocks: their Q is not the
// steady-state mean the paper's claims are about.
void write_steadiness(std::ostream& md, const ValidationData& data) {
  std::size_t checked = 0;
  std::vector<std::string> unsteady;
  for (const v1::RunResult* r : distinct_runs(data)) {
    const auto& s = r->summary();
    if (!s.has_flow_rate_drift()) continue;
    ++checked;
    if (s.steady_flow()) continue;
    char text[200];
    std::snprintf(text, sizeof text, "run %lld (%s, W = %g cm, seed %llu): %+.1f ± %.1f %%",
                  static_cast<long long>(s.run_id()), point_label(axes_of(s)).c_str(), s.width_cm(),
                  static_cast<unsigned long long>(s.seed()), 100 * s.flow_rate_drift(),
                  100 * s.flow_rate_drift_error());
    unsteady.push_back(text);
  }
  md << "\n## Steady flow\n\nQ is a steady-state mean. A run whose second half of blocks "
        "differs from its first by more than "
     << 100 * measure::kSteadyDriftLimit
     << " %, resolved at 2σ, was still changing while it was measured, and its Q is neither the "
        "start's nor the steady value (docs/model.md, \"Steady flow\"). "
     << "The runs tables' drift column gives each run's second half against its first, bold "
        "where it was not steady. Of the "
     << checked << " runs with " << 2 * measure::kDriftBlocksPerHalf << " blocks or more, "
     << unsteady.size() << (unsteady.size() == 1 ? " was" : " were") << " not steady"
     << (unsteady.empty() ? "." : ":") << "\n\n";
  for (const auto& u : unsteady) md << "- " << u << "\n";
}

void write_runs_table(std::ostream& md, const Study& study,
                      const std::vector<std::optional<std::int64_t>>& ids,
                      const std::vector<v1::RunResult>& runs, const char* missing_run_text) {
  md << "| point | run | ended | Q (beads/s) | drift (%) | a | b | φ_c | v_c (cm/s) | J_c (cm/s) "
        "| wall time (s) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < study.points.size(); ++i) {
    const auto run = std::find_if(runs.begin(), runs.end(), [&](const v1::RunResult& r) {
      return ids[i] && r.summary().run_id() == *ids[i];
    });
    if (run == runs.end()) {
      md << "| " << study.points[i].label << " | — | "
         << (ids[i] ? "not found in the store" : missing_run_text) << " | | | | | | | | |\n";
      continue;
    }
    const auto& s = run->summary();
    md << "| " << study.points[i].label << " | " << s.run_id() << " | " << s.state() << " | "
       << optional_number(s.has_flow_rate_mean_beads_per_s(), s.flow_rate_mean_beads_per_s(),
                          "%.0f")
       << (s.has_flow_rate_sem_beads_per_s()
               ? " ± " + optional_number(true, s.flow_rate_sem_beads_per_s(), "%.0f")
               : "")
       << " | " << drift_cell(*run) << " | " << optional_number(s.has_a(), s.a(), "%.3f") << " | "
       << optional_number(s.has_b(), s.b(), "%.3f") << " | "
       << optional_number(s.has_phi_c(), s.phi_c(), "%.3f") << " | "
       << optional_number(s.has_v_c_cm_s(), s.v_c_cm_s(), "%.1f") << " | "
       << optional_number(s.has_j_c_cm_s(), s.j_c_cm_s(), "%.1f") << " | "
       << optional_number(true, run->report().wall_time_s(), "%.0f") << " |\n";
  }
}

std::string fit_text(bool has, const v1::FitValue& v) {
  if (!has) return "—";
  char text[64];
  std::snprintf(text, sizeof text, "%.4g ± %.2g", v.value(), v.error());
  return text;
}

// The cross-run fit of a study's runs, one row per group (Fig. 5's γ, φ_∞, α₁, α₂ for each β).
void write_fit_table(std::ostream& md, const v1::FitResponse& fits) {
  md << "The cross-run fit (Eqs. 4 to 6) of each group:\n\n"
        "| β (°) | ε (d) | μ_w | runs | γ | φ_∞ | α₁ | α₂ (cm) | Pearson r | why not |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : fits.groups()) {
    std::string why;
    for (const auto& e : g.errors()) why += (why.empty() ? "" : "; ") + e;
    md << "| " << g.hopper_angle_deg() << " | " << g.gap_over_d() << " | " << g.plate_friction()
       << " | " << g.runs_size() << " | " << fit_text(g.has_gamma(), g.gamma()) << " | "
       << fit_text(g.has_phi_inf(), g.phi_inf()) << " | " << fit_text(g.has_alpha1(), g.alpha1())
       << " | " << fit_text(g.has_alpha2_cm(), g.alpha2_cm()) << " | "
       << optional_number(law_is_fitted(g), g.pearson_r(), "%.4f") << " | " << cell(why) << " |\n";
  }
  md << "\n";
}

// The wall time of the runs' own simulations, each counted once (two studies may share a run),
// wherever and whenever it ran: a validation resumed over several sittings took this long.
double simulation_wall_time_s(const ValidationData& data) {
  double total = 0;
  for (const v1::RunResult* r : distinct_runs(data)) total += r->report().wall_time_s();
  return total;
}

// The report: the header, one row per claim, then each study's figures and runs. Returns the
// number of claims that failed.
int write_report(const fs::path& path, const ValidationPlan& plan, std::size_t first_seed_points,
                 const PointRuns& runs, const ValidationData& data,
                 const std::vector<FigureFile>& figures, double wall_s, bool quiet) {
  std::ofstream md(path);
  const std::size_t repeated = point_count(plan) - first_seed_points;
  md << "# siloflow validation at the " << to_string(plan.scale) << " scale\n\n"
     << "Written " << utc_now() << " by `siloflow validate --scale " << to_string(plan.scale)
     << "`, engine " << SILOFLOW_ENGINE_VERSION << ". Runs: " << point_count(plan) << " points ("
     << first_seed_points << " with seed 1, " << repeated
     << " repeated with further seeds for claims not resolved), " << runs.run << " simulated now, "
     << runs.reused << " taken from " << runs.where << ", " << runs.failed << " failed"
     << (runs.not_run > 0 ? ", " + std::to_string(runs.not_run) + " not run yet (--report-only)"
                          : std::string())
     << "; " << static_cast<long>(wall_s) << " s of wall time for this command, and "
     << static_cast<long>(simulation_wall_time_s(data))
     << " s for the runs' simulations, each counted once wherever and whenever it ran.\n\n"
     << plan.note << "\n\n";
  if (!plan.meaningful)
    md << "**Not meaningful:** the verdicts below test the pipeline, not the physics.\n\n";
  if (runs.not_run > 0) {
    md << "**Interim:** " << runs.not_run << (runs.not_run == 1 ? " point has" : " points have")
       << " no run yet. A claim with none of its runs is not run; one with some "
          "gives its verdict on those, which may change.\n\n";
  }
  md << "The claims are those of docs/validation.md, each with its tolerance stated in the code "
        "before any run (client/validate_claims.cc). Uncertainties are one standard error (a "
        "run's Q from overlapping batches of "
     << measure::kFlowRateBatchBlocks
     << " of its blocks, which are correlated; at the quick scale, runs of one point with other "
        "seeds still spread some 1.3 times as much: docs/model.md, \"Flow rate\"); a "
        "difference or a trend is resolved when it is more than 2σ from zero.\n\n"
        "## Claims\n\n| claim | the paper | siloflow | tolerance, and why | verdict |\n"
        "|---|---|---|---|---|\n";
  int counts[4] = {0, 0, 0, 0};
  for (const auto& claim : validation_claims()) {
    const ClaimResult r = claim.check(data);
    ++counts[static_cast<int>(r.verdict)];
    md << "| " << claim.id << " | " << cell(claim.paper) << " | " << cell(r.value) << " | "
       << cell(claim.tolerance) << " | **" << to_string(r.verdict) << "** |\n";
  }
  md << "\n"
     << counts[0] << " pass, " << counts[1] << " fail, " << counts[2] << " not resolved, "
     << counts[3] << " not run.\n";
  write_steadiness(md, data);
  for (const auto& study : plan.studies) {
    md << "\n## " << study.title << "\n\n";
    for (const auto& f : figures) {
      if (f.study != study.name) continue;
      if (f.problem.empty()) {
        md << "![" << f.caption << "](" << f.file << ")\n\n*" << f.caption << "*\n\n";
      } else {
        md << "*" << f.caption << ": not drawn (" << cell(f.problem) << ")*\n\n";
      }
    }
    if (study.name == "fig2b") write_fit_table(md, data.fits(study.name));
    write_runs_table(md, study, runs.ids.at(study.name), data.study(study.name),
                     runs.missing_run_text);
  }
  if (!quiet) {
    std::fprintf(stderr, "validate: %d pass, %d fail, %d not resolved, %d not run; wrote %s\n",
                 counts[0], counts[1], counts[2], counts[3], path.c_str());
  }
  return counts[1];
}

// Each study's stored runs, read back from where they went, after those `data` holds already.
void read_runs(const PointRuns& runs, RunSource& source, ValidationData& data) {
  for (const auto& [study, study_ids] : runs.ids) {
    for (const auto& id : study_ids) {
      if (!id) continue;
      if (auto run = source.run(*id)) data.runs[study].push_back(std::move(*run));
    }
  }
}

// The points of every claim that is not resolved and says which runs would narrow it, again with
// `seed`: a plan of those points alone, by study.
ValidationPlan repeats(const ValidationPlan& plan, const ValidationData& data, std::uint64_t seed) {
  std::map<std::string, std::vector<SweepPoint>> wanted;
  for (const auto& claim : validation_claims()) {
    const ClaimResult r = claim.check(data);
    if (r.verdict != Verdict::not_resolved) continue;
    auto& points = wanted[claim.figure];
    points.insert(points.end(), r.to_repeat.begin(), r.to_repeat.end());
  }
  ValidationPlan out = plan;
  out.studies.clear();
  for (const auto& study : plan.studies) {
    const auto it = wanted.find(study.name);
    if (it == wanted.end()) continue;
    auto points = with_seed(study, it->second, seed);
    if (!points.empty()) out.studies.push_back({study.name, study.title, std::move(points)});
  }
  return out;
}

// `more`'s runs after `runs`' and its points after `plan`'s, study by study, so that each study's
// ids stay in the order of its points.
void append(ValidationPlan& plan, PointRuns& runs, const ValidationPlan& more_plan,
            const PointRuns& more, RunSource& source, ValidationData& data) {
  for (const auto& study : more_plan.studies) {
    auto into = std::find_if(plan.studies.begin(), plan.studies.end(),
                             [&](const Study& s) { return s.name == study.name; });
    if (into == plan.studies.end()) throw std::logic_error("a repeat of no study: " + study.name);
    into->points.insert(into->points.end(), study.points.begin(), study.points.end());
    const auto& ids = more.ids.at(study.name);
    runs.ids[study.name].insert(runs.ids[study.name].end(), ids.begin(), ids.end());
  }
  runs.reused += more.reused, runs.run += more.run, runs.failed += more.failed;
  runs.not_run += more.not_run;
  read_runs(more, source, data);  // only the new runs: the others are read already
}

}  // namespace

int validate_command(const ValidateOptions& o) {
  ValidationPlan plan = validation_plan(parse_validation_scale(o.scale));
  if (o.max_seeds > 0) plan.max_seeds = o.max_seeds;
  const fs::path dir(o.out);
  QueryOptions where;  // where the runs are read back from: the server, or the local store
  where.db = o.db.empty() ? (dir / "runs.sqlite").string() : o.db;
  const bool on_server = o.server.configured() && !o.local && o.db.empty();
  if (on_server && o.report_only) {
    throw UsageError(
        "--report-only reads a local store, and a server is configured: add --local (the "
        "report folder's runs.sqlite) or --db FILE");
  }
  if (o.report_only && !fs::exists(where.db)) {
    throw UsageError("--report-only: no store at " + where.db +
                     " (the validation's runs go there; --db names another)");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw UsageError("--out: cannot create " + o.out + ": " + ec.message());
  if (on_server) where.db.clear();
  const auto started = std::chrono::steady_clock::now();
  auto run_plan = [&](const ValidationPlan& p) {
    return on_server ? run_on_server(p, o) : run_here(p, o, where.db);
  };
  ValidationPlan executed = plan;  // the plan, then the points repeated with further seeds
  PointRuns runs = run_plan(plan);
  const auto source = open_run_source(where, o.server);
  ValidationData data;
  read_runs(runs, *source, data);
  // An interim report goes no further than the runs the validation has decided on: the seeds of
  // round k + 1 follow from round k's verdicts, which need all of its points.
  for (int seed = 2; seed <= plan.max_seeds && runs.not_run == 0; ++seed) {
    const ValidationPlan again = repeats(plan, data, static_cast<std::uint64_t>(seed));
    if (again.studies.empty()) break;
    if (!o.quiet) {
      std::fprintf(stderr, "validate: %zu points again with seed %d, for claims not resolved\n",
                   point_count(again), seed);
    }
    append(executed, runs, again, run_plan(again), *source, data);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  const auto figures = draw_figures(data, dir);
  const int failed = write_report(dir / "REPORT.md", executed, point_count(plan), runs, data,
                                  figures, wall_s, o.quiet);
  // An interim report's verdicts are not the validation's: its exit status is 0 whatever they are.
  return plan.meaningful && failed > 0 && runs.not_run == 0 ? 1 : 0;
}

}  // namespace siloflow::cli
