#include "client/subcommands.h"

#include <cstdio>
#include <memory>
#include <thread>

#include "client/analysis_commands.h"
#include "client/query_commands.h"
#include "client/remote.h"
#include "client/run_command.h"
#include "client/run_options.h"
#include "client/run_source.h"
#include "client/sweep_command.h"
#include "client/validate_command.h"
#include "wire/spec_convert.h"

namespace siloflow::cli {
namespace {

// Each registration keeps its options in a struct of its own, owned by the subcommand's action.
template <typename Options>
std::shared_ptr<Options> options() {
  return std::make_shared<Options>();
}

Subcommand add_run(CLI::App& parser) {
  struct Options {
    RunOptions run;
    int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    bool json = false, quiet = false;
    StoreChoice where;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand("run", "Simulate one discharge here, no server needed");
  o->run.add_to(*c);
  c->add_option("--threads", o->threads, "Threads of the engine (default: all cores)")
      ->check(CLI::Range(1, 1024))
      ->group("Execution");
  c->add_flag("--json", o->json, "Print one JSON object on stdout instead of the summary")
      ->group("Output");
  c->add_flag("--quiet", o->quiet, "No progress display on stderr")->group("Output");
  c->add_option("--db", o->where.db,
                "Store the run in this SQLite file (default: the per-user store)")
      ->group("Output");
  c->add_flag(
       "--no-store", [o](std::int64_t) { o->where.store = false; }, "Do not store the run")
      ->group("Output");
  c->footer(
      "Example: siloflow run --width 8cm --radius 0.75cm --beads 2000 --reinject --blocks 16");
  return {c, [o] { return run_command(o->run, o->threads, o->json, o->quiet, o->where); }};
}

Subcommand add_submit(CLI::App& parser) {
  struct Options {
    RunOptions run;
    ServerOptions server;
    JobOptions job;
    int threads = 0;
    bool skip_cache = false, watch = false, json = false;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand("submit", "Queue one run on the lab's server");
  o->run.add_to(*c);  // the same physical options as run
  o->server.add_to(*c);
  o->job.add_to(*c);
  c->add_option("--threads", o->threads, "Engine threads on the worker (default: its own)")
      ->check(CLI::Range(1, 256))
      ->group("Job");
  c->add_flag("--skip-cache", o->skip_cache, "Run even if identical work has finished")
      ->group("Job");
  c->add_flag("--watch", o->watch, "Follow the job to its end")->group("Job");
  c->add_flag("--json", o->json, "Print {\"job_id\": ...} (with --watch: events)")->group("Output");
  c->footer("Example: siloflow submit --radius 1.5cm --beta 30 --watch");
  return {c, [o] {
            v1::SubmitRequest req;
            req.set_request_id(new_request_id());
            *req.mutable_spec() = wire::to_job_spec(o->run.resolve(), o->threads);
            req.set_priority(o->job.priority);
            req.set_label(o->job.label);
            req.set_skip_cache(o->skip_cache);
            Remote remote(o->server);
            return submit_command(remote, req, o->json, o->watch);
          }};
}

Subcommand add_sweep(CLI::App& parser) {
  struct Options {
    RunOptions base;
    SweepOptions sweep;
    ServerOptions server;
    JobOptions job;
  };
  auto o = options<Options>();
  CLI::App* c =
      parser.add_subcommand("sweep", "Queue the Cartesian product of lists of beta, R, gap, mu_w");
  o->base.add_to(*c);
  // The sweep's own lists take over these four options from the base run.
  for (const char* name : {"--beta", "--radius", "--gap", "--wall-friction"}) {
    c->remove_option(c->get_option(name));
  }
  o->sweep.add_to(*c);
  o->server.add_to(*c);
  o->job.add_to(*c);
  c->footer(
      "Example: siloflow sweep --beta 0,30,60 --radius 0.5cm:2.5cm:0.25cm --gap 1.10d "
      "--wall-friction 0,0.2,0.4 --seeds 3 --watch");
  return {c, [o] {
            Remote remote(o->server);
            return sweep_command(remote, o->base, o->sweep, o->job);
          }};
}

Subcommand add_watch(CLI::App& parser) {
  struct Options {
    std::string job, sweep;
    bool json = false;
    ServerOptions server;
  };
  auto o = options<Options>();
  CLI::App* c =
      parser.add_subcommand("watch", "Follow a job (progress, blocks, result) or a whole sweep");
  auto* job = c->add_option("JOB", o->job, "The job's id");
  c->add_option("--sweep", o->sweep, "Follow a whole sweep (its id, as sweep printed it)")
      ->excludes(job);
  o->server.add_to(*c);
  c->add_flag("--json", o->json, "One JSON event per line")->group("Output");
  c->footer("Example: siloflow watch 17     siloflow watch --sweep s82b2d65788e3");
  return {c, [o] {
            if (o->job.empty() && o->sweep.empty()) {
              throw UsageError("give a JOB id, or --sweep SWEEP_ID");
            }
            Remote remote(o->server);
            return o->sweep.empty() ? watch_command(remote, o->job, o->json)
                                    : watch_sweep_command(remote, o->sweep, o->json);
          }};
}

Subcommand add_jobs(CLI::App& parser) {
  struct Options {
    std::string state;
    bool mine = false, json = false;
    ServerOptions server;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand("jobs", "List the server's jobs");
  c->add_option("--state", o->state, "queued, running, succeeded, failed, ...");
  c->add_flag("--mine", o->mine, "Only your jobs (those of the user your token names)");
  c->add_flag("--json", o->json, "An array of jobs");
  o->server.add_to(*c);
  return {c, [o] {
            Remote remote(o->server);
            return jobs_command(remote, o->state, o->mine, o->json);
          }};
}

Subcommand add_cancel(CLI::App& parser) {
  struct Options {
    std::vector<std::string> jobs;
    ServerOptions server;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand("cancel", "Cancel jobs (yours, or any as an admin)");
  c->add_option("JOB", o->jobs, "Job ids")->required();
  o->server.add_to(*c);
  return {c, [o] {
            Remote remote(o->server);
            return cancel_command(remote, o->jobs);
          }};
}

// The options of the commands that read runs: filters, the store, the server.
struct RunQuery {
  QueryOptions query;
  ServerOptions server;
  void add_to(CLI::App& c, bool filters) {
    if (filters) query.add_filters(c);
    query.add_store(c);
    server.add_to(c);
  }
  std::unique_ptr<RunSource> source() const { return open_run_source(query, server); }
};

Subcommand add_runs(CLI::App& parser) {
  auto o = options<RunQuery>();
  CLI::App* c = parser.add_subcommand("runs", "List stored runs as a table (or --json, --csv)");
  o->add_to(*c, true);
  c->add_flag("--json", o->query.json, "An array of runs as JSON")->group("Output");
  c->add_flag("--csv", o->query.csv, "CSV with a header that names units")->group("Output");
  c->add_option("--sort", o->query.sort, "Order by id, beta, R, gap, mu_w or Q")->group("Output");
  c->footer("Example: siloflow runs --radius 0.5cm..1cm --wall-friction 0.23 --sort R");
  return {c, [o] { return runs_command(*o->source(), o->query); }};
}

Subcommand add_show(CLI::App& parser) {
  struct Options : RunQuery {
    std::int64_t run_id = 0;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand("show", "Every parameter and result of one stored run");
  c->add_option("RUN", o->run_id, "The run's id (see siloflow runs)")->required();
  o->add_to(*c, false);
  c->add_flag("--json", o->query.json, "The whole run as one JSON object")->group("Output");
  c->footer("Example: siloflow show 12 --local --json");
  return {c, [o] { return show_command(*o->source(), o->run_id, o->query.json); }};
}

Subcommand add_export(CLI::App& parser) {
  struct Options : RunQuery {
    ExportOptions out;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand("export", "Write runs, blocks, profiles or crossings");
  o->add_to(*c, true);
  c->add_option("--what", o->out.what, "runs, blocks, profiles or crossings")->group("Output");
  c->add_option("--format", o->out.format, "csv or json")->group("Output");
  c->add_option("--out", o->out.out, "File to write (default stdout)")->group("Output");
  c->footer("Example: siloflow export --beta 30 --what blocks --format csv --out b.csv");
  return {c, [o] { return export_command(*o->source(), o->query, o->out); }};
}

Subcommand add_fit(CLI::App& parser) {
  struct Options : RunQuery {
    bool json = false;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand(
      "fit", "Cross-run fits per (beta, gap, mu_w): gamma, phi_inf, alpha1, alpha2, Beverloo");
  o->add_to(*c, true);
  c->add_flag("--json", o->json, "The fits as JSON")->group("Output");
  c->footer("Example: siloflow fit --beta 30 --gap 1.10d");
  return {c, [o] { return fit_command(*o->source(), o->query, o->json); }};
}

Subcommand add_plot(CLI::App& parser) {
  struct Options : RunQuery {
    PlotOptions plot;
  };
  auto o = options<Options>();
  CLI::App* c = parser.add_subcommand("plot", "Draw a PNG figure with gnuplot");
  c->add_option("KIND", o->plot.kind, "flow-rate, profiles, centre, wall-friction or fluctuations")
      ->required();
  o->add_to(*c, true);
  c->add_option("--out", o->plot.out, "The PNG to write")->required()->group("Output");
  c->footer("Example: siloflow plot flow-rate --gap 1.10d --wall-friction 0.23 --out q.png");
  return {c, [o] { return plot_command(*o->source(), o->query, o->plot); }};
}

Subcommand add_config(CLI::App& parser) {
  auto o = options<ServerOptions>();
  CLI::App* c = parser.add_subcommand("config", "Show the server, token and store in effect");
  o->add_to(*c);
  return {c, [o] { return config_command(*o); }};
}

// Subcommands and their options, read off the parser itself so the script never goes stale.
int print_bash_completion(CLI::App& parser) {
  std::printf(
      "# bash completion for siloflow\n_siloflow() {\n  local cur=${COMP_WORDS[COMP_CWORD]}\n"
      "  if [ $COMP_CWORD -eq 1 ]; then\n    COMPREPLY=($(compgen -W \"");
  const auto all = parser.get_subcommands([](CLI::App*) { return true; });
  for (const auto* sub : all) std::printf("%s ", sub->get_name().c_str());
  std::printf("\" -- \"$cur\"))\n    return\n  fi\n  case ${COMP_WORDS[1]} in\n");
  for (const auto* sub : all) {
    std::printf("    %s) COMPREPLY=($(compgen -W \"", sub->get_name().c_str());
    for (const auto* opt : sub->get_options()) {
      for (const auto& name : opt->get_lnames()) std::printf("--%s ", name.c_str());
    }
    std::printf("\" -- \"$cur\")) ;;\n");
  }
  std::printf("  esac\n}\ncomplete -F _siloflow siloflow\n");
  return 0;
}

Subcommand add_completion(CLI::App& parser) {
  auto shell = options<std::string>();
  CLI::App* c = parser.add_subcommand("completion", "Print a shell completion script");
  c->add_option("SHELL", *shell, "bash")->required()->check(CLI::IsMember({"bash"}));
  c->footer("Example: source <(siloflow completion bash)");
  return {c, [&parser, shell] { return print_bash_completion(parser); }};
}

Subcommand add_validate(CLI::App& parser) {
  auto o = options<ValidateOptions>();
  o->threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App* c = parser.add_subcommand(
      "validate", "Run the sweeps behind the paper's figures and write a report of its claims");
  c->add_option("--scale", o->scale,
                "tiny (minutes: the pipeline only), quick (hours: the physics in narrower silos) "
                "or paper (the paper's system: for a cluster)")
      ->check(CLI::IsMember({"tiny", "quick", "paper"}))
      ->capture_default_str();
  c->add_option("--out", o->out, "The report's folder: REPORT.md and its PNG figures")
      ->capture_default_str();
  c->add_option("--db", o->db,
                "Take and keep the runs in this store (default: runs.sqlite in the report's "
                "folder); a stored run of the same work is reused")
      ->group("Store");
  c->add_flag("--local", o->local, "Run here even when a server is configured")->group("Store");
  o->server.add_to(*c);
  c->add_option("--threads", o->threads,
                "Threads of the engine, when run here (default: all cores)")
      ->check(CLI::Range(1, 1024));
  c->add_option("--max-seeds", o->max_seeds,
                "Seeds in all for the points of claims not resolved, each round one more seed "
                "(default: the scale's, tiny 2, quick 1, paper 3)")
      ->check(CLI::Range(1, 5));
  c->add_flag("--quiet", o->quiet, "No progress display on stderr");
  c->add_flag("--report-only", o->report_only,
              "Simulate nothing: write the report from the runs the local store holds (an "
              "interim report of a validation still under way)")
      ->group("Store");
  c->footer(
      "Runs on the lab's server when one is configured (each point a job), else here.\n"
      "Example: siloflow validate --scale tiny --out validation");
  return {c, [o] { return validate_command(*o); }};
}

}  // namespace

std::vector<Subcommand> register_subcommands(CLI::App& parser) {
  return {add_run(parser),    add_submit(parser),     add_sweep(parser),  add_watch(parser),
          add_jobs(parser),   add_cancel(parser),     add_runs(parser),   add_show(parser),
          add_config(parser), add_completion(parser), add_export(parser), add_fit(parser),
          add_plot(parser),   add_validate(parser)};
}

}  // namespace siloflow::cli
