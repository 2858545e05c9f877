// siloflow: the command line. `siloflow run` simulates one discharge in this process.
#include <pwd.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <thread>

#include "client/analysis_commands.h"
#include "client/json_output.h"
#include "client/progress_display.h"
#include "client/query_commands.h"
#include "client/remote.h"
#include "client/report_text.h"
#include "client/run_options.h"
#include "client/run_source.h"
#include "client/sweep_command.h"
#include "client/units.h"
#include "core/dem/simulation.h"
#include "core/protocol/discharge.h"
#include "storage/run_store.h"
#include "wire/job_key.h"
#include "wire/run_report.h"
#include "wire/spec_convert.h"

namespace {

constexpr int kExitUsage = 2;

struct StoreChoice {
  std::string db;  // empty: the per-user default
  bool store = true;
};

// The owner of an embedded run: the user running it.
std::string current_user() {
  if (const char* u = std::getenv("USER"); u && *u) return u;
  if (const passwd* pw = getpwuid(geteuid()); pw && pw->pw_name) return pw->pw_name;
  return "unknown";
}

int run_command(const siloflow::cli::RunOptions& options, int threads, bool json, bool quiet,
                const StoreChoice& where) {
  using namespace siloflow;
  const protocol::DischargeSpec spec = options.resolve();
  // Open the store before the run, so that a bad path fails in a second, not after an hour.
  std::unique_ptr<storage::RunStore> store;
  if (where.store) {
    try {
      store = std::make_unique<storage::RunStore>(where.db.empty() ? storage::default_store_path()
                                                                   : where.db);
    } catch (const std::exception& e) {
      throw cli::UsageError(std::string("--db: ") + e.what());
    }
  }
  cli::ProgressDisplay progress(stderr, !quiet);
  protocol::DischargeResult result;
  try {
    result = protocol::run_discharge(spec, threads, &progress);
  } catch (const dem::SimulationError& e) {
    progress.finish();
    std::fprintf(stderr, "siloflow run: the simulation failed: %s\n", e.what());
    return 1;
  }
  progress.finish();
  v1::RunResult run;
  *run.mutable_report() = wire::to_run_report(spec, result);
  if (store) {
    const auto id = store->insert(run.report(), wire::job_key(spec), current_user());
    *run.mutable_summary() = store->get(id)->summary();
    if (!quiet)
      std::fprintf(stderr, "stored as run %lld in %s\n", static_cast<long long>(id),
                   store->path().c_str());
  }
  if (json) {
    std::cout << cli::message_json(run).dump(2) << "\n";
  } else {
    std::cout << cli::run_report_text(run.report());
  }
  return result.end == protocol::DischargeEnd::kMeasured ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"siloflow: DEM simulations of quasi-2D silo and hopper discharge"};
  app.require_subcommand(1);
  app.footer("Lengths take units: 1cm, 10mm, 1.10d (bead diameters); plain numbers are CGS.");

  siloflow::cli::RunOptions run_options;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool json = false, quiet = false;
  CLI::App* run = app.add_subcommand("run", "Simulate one discharge here, no server needed");
  run_options.add_to(*run);
  run->add_option("--threads", threads, "Threads of the engine (default: all cores)")
      ->check(CLI::Range(1, 1024))
      ->group("Execution");
  run->add_flag("--json", json, "Print one JSON object on stdout instead of the summary")
      ->group("Output");
  run->add_flag("--quiet", quiet, "No progress display on stderr")->group("Output");
  StoreChoice where;
  run->add_option("--db", where.db,
                  "Store the run in this SQLite file (default: the per-user store)")
      ->group("Output");
  run->add_flag(
         "--no-store", [&](std::int64_t) { where.store = false; }, "Do not store the run")
      ->group("Output");
  run->footer(
      "Example: siloflow run --width 8cm --radius 0.75cm --beads 2000 --reinject --blocks 16");

  siloflow::cli::ServerOptions server;
  // submit: the same physical options as run, to a server.
  siloflow::cli::RunOptions submit_options;
  int priority = 0, submit_threads = 0;
  bool skip_cache = false, follow = false, submit_json = false;
  CLI::App* submit = app.add_subcommand("submit", "Queue one run on the lab's server");
  submit_options.add_to(*submit);
  server.add_to(*submit);
  submit->add_option("--priority", priority, "Higher runs first (default 0)")->group("Job");
  submit->add_option("--threads", submit_threads, "Engine threads on the worker (default: its own)")
      ->check(CLI::Range(1, 256))
      ->group("Job");
  submit->add_flag("--skip-cache", skip_cache, "Run even if identical work has finished")
      ->group("Job");
  submit->add_flag("--watch", follow, "Follow the job to its end")->group("Job");
  submit->add_flag("--json", submit_json, "Print {\"job_id\": ...} (with --watch: events)")
      ->group("Output");
  submit->footer("Example: siloflow submit --radius 1.5cm --beta 30 --watch");

  siloflow::cli::RunOptions sweep_base;
  siloflow::cli::SweepOptions sweep_options;
  CLI::App* sweep =
      app.add_subcommand("sweep", "Queue the Cartesian product of lists of beta, R, gap, mu_w");
  sweep_base.add_to(*sweep);
  // The sweep's own lists take over these four options from the base run.
  for (const char* name : {"--beta", "--radius", "--gap", "--wall-friction"}) {
    sweep->remove_option(sweep->get_option(name));
  }
  sweep_options.add_to(*sweep);
  server.add_to(*sweep);
  sweep->add_option("--priority", priority, "Higher runs first (default 0)")->group("Job");
  sweep->footer(
      "Example: siloflow sweep --beta 0,30,60 --radius 0.5cm:2.5cm:0.25cm --gap 1.10d "
      "--wall-friction 0,0.2,0.4 --seeds 3 --watch");

  std::string watch_job;
  bool watch_json = false;
  CLI::App* watch =
      app.add_subcommand("watch", "Follow a job (progress, blocks, result) or a whole sweep");
  std::string watch_sweep;
  auto* watch_job_option = watch->add_option("JOB", watch_job, "The job's id");
  watch->add_option("--sweep", watch_sweep, "Follow a whole sweep (its id, as sweep printed it)")
      ->excludes(watch_job_option);
  server.add_to(*watch);
  watch->add_flag("--json", watch_json, "One JSON event per line")->group("Output");
  watch->footer("Example: siloflow watch 17     siloflow watch --sweep s82b2d65788e3");

  std::string jobs_state;
  bool jobs_mine = false, jobs_json = false;
  CLI::App* jobs = app.add_subcommand("jobs", "List the server's jobs");
  jobs->add_option("--state", jobs_state, "queued, running, succeeded, failed, ...");
  jobs->add_flag("--mine", jobs_mine, "Only your jobs");
  jobs->add_flag("--json", jobs_json, "An array of jobs");
  server.add_to(*jobs);

  std::vector<std::string> cancel_jobs;
  CLI::App* cancel = app.add_subcommand("cancel", "Cancel jobs (yours, or any as an admin)");
  cancel->add_option("JOB", cancel_jobs, "Job ids")->required();
  server.add_to(*cancel);

  siloflow::cli::QueryOptions query;
  CLI::App* runs = app.add_subcommand("runs", "List stored runs as a table (or --json, --csv)");
  query.add_filters(*runs);
  query.add_store(*runs);
  server.add_to(*runs);
  runs->add_flag("--json", query.json, "An array of runs as JSON")->group("Output");
  runs->add_flag("--csv", query.csv, "CSV with a header that names units")->group("Output");
  runs->add_option("--sort", query.sort, "Order by id, beta, R, gap, mu_w or Q")->group("Output");
  runs->footer("Example: siloflow runs --radius 0.5cm..1cm --wall-friction 0.23 --sort R");
  std::int64_t run_id = 0;
  CLI::App* show = app.add_subcommand("show", "Every parameter and result of one stored run");
  show->add_option("RUN", run_id, "The run's id (see siloflow runs)")->required();
  query.add_store(*show);
  server.add_to(*show);
  show->add_flag("--json", query.json, "The whole run as one JSON object")->group("Output");
  show->footer("Example: siloflow show 12 --local --json");

  CLI::App* config = app.add_subcommand("config", "Show the server, token and store in effect");
  server.add_to(*config);
  std::string shell;
  CLI::App* completion = app.add_subcommand("completion", "Print a shell completion script");
  completion->add_option("SHELL", shell, "bash")->required()->check(CLI::IsMember({"bash"}));
  completion->footer("Example: source <(siloflow completion bash)");

  siloflow::cli::ExportOptions export_options;
  CLI::App* exporter = app.add_subcommand("export", "Write runs, blocks, profiles or crossings");
  query.add_filters(*exporter);
  query.add_store(*exporter);
  server.add_to(*exporter);
  exporter->add_option("--what", export_options.what, "runs, blocks, profiles or crossings")
      ->group("Output");
  exporter->add_option("--format", export_options.format, "csv or json")->group("Output");
  exporter->add_option("--out", export_options.out, "File to write (default stdout)")
      ->group("Output");
  exporter->footer("Example: siloflow export --beta 30 --what blocks --format csv --out b.csv");

  bool fit_json = false;
  CLI::App* fitter = app.add_subcommand(
      "fit", "Cross-run fits per (beta, gap, mu_w): gamma, phi_inf, alpha1, alpha2, Beverloo");
  query.add_filters(*fitter);
  query.add_store(*fitter);
  server.add_to(*fitter);
  fitter->add_flag("--json", fit_json, "The fits as JSON")->group("Output");
  fitter->footer("Example: siloflow fit --beta 30 --gap 1.10d");

  siloflow::cli::PlotOptions plot_options;
  CLI::App* plotter = app.add_subcommand("plot", "Draw a PNG figure with gnuplot");
  plotter
      ->add_option("KIND", plot_options.kind,
                   "flow-rate, profiles, centre, wall-friction or fluctuations")
      ->required();
  query.add_filters(*plotter);
  query.add_store(*plotter);
  server.add_to(*plotter);
  plotter->add_option("--out", plot_options.out, "The PNG to write")->required()->group("Output");
  plotter->footer("Example: siloflow plot flow-rate --gap 1.10d --wall-friction 0.23 --out q.png");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "siloflow: %s (see siloflow --help)\n", e.what());
    return kExitUsage;
  }
  const std::string command = app.get_subcommands().front()->get_name();
  try {
    if (run->parsed()) return run_command(run_options, threads, json, quiet, where);
    // Queries go to the server when one is configured, unless --local or --db says otherwise.
    if (runs->parsed()) {
      return siloflow::cli::runs_command(*siloflow::cli::open_run_source(query, server), query);
    }
    if (show->parsed()) {
      return siloflow::cli::show_command(*siloflow::cli::open_run_source(query, server), run_id,
                                         query.json);
    }
    if (submit->parsed()) {
      siloflow::v1::SubmitRequest req;
      req.set_request_id(siloflow::cli::new_request_id());
      *req.mutable_spec() = siloflow::wire::to_job_spec(submit_options.resolve(), submit_threads);
      req.set_priority(priority);
      req.set_skip_cache(skip_cache);
      siloflow::cli::Remote remote(server);
      return siloflow::cli::submit_command(remote, req, submit_json, follow);
    }
    if (config->parsed()) return siloflow::cli::config_command(server);
    if (completion->parsed()) {
      // Subcommands and their options, read off the parser itself so it never goes stale.
      std::printf(
          "# bash completion for siloflow\n_siloflow() {\n  local cur=${COMP_WORDS[COMP_CWORD]}\n"
          "  if [ $COMP_CWORD -eq 1 ]; then\n    COMPREPLY=($(compgen -W \"");
      for (const auto* sub : app.get_subcommands([](CLI::App*) { return true; })) {
        std::printf("%s ", sub->get_name().c_str());
      }
      std::printf("\" -- \"$cur\"))\n    return\n  fi\n  case ${COMP_WORDS[1]} in\n");
      for (const auto* sub : app.get_subcommands([](CLI::App*) { return true; })) {
        std::printf("    %s) COMPREPLY=($(compgen -W \"", sub->get_name().c_str());
        for (const auto* opt : sub->get_options()) {
          for (const auto& name : opt->get_lnames()) std::printf("--%s ", name.c_str());
        }
        std::printf("\" -- \"$cur\")) ;;\n");
      }
      std::printf("  esac\n}\ncomplete -F _siloflow siloflow\n");
      return 0;
    }
    if (exporter->parsed()) {
      return siloflow::cli::export_command(*siloflow::cli::open_run_source(query, server), query,
                                           export_options);
    }
    if (fitter->parsed()) {
      return siloflow::cli::fit_command(*siloflow::cli::open_run_source(query, server), query,
                                        fit_json);
    }
    if (plotter->parsed()) {
      return siloflow::cli::plot_command(*siloflow::cli::open_run_source(query, server), query,
                                         plot_options);
    }
    if (sweep->parsed()) {
      siloflow::cli::Remote remote(server);
      return siloflow::cli::sweep_command(remote, sweep_base, sweep_options, priority);
    }
    if (watch->parsed()) {
      siloflow::cli::Remote remote(server);
      if (!watch_sweep.empty()) {
        return siloflow::cli::watch_sweep_command(remote, watch_sweep, watch_json);
      }
      if (watch_job.empty()) throw siloflow::cli::UsageError("give a JOB id, or --sweep SWEEP_ID");
      return siloflow::cli::watch_command(remote, watch_job, watch_json);
    }
    if (jobs->parsed()) {
      siloflow::cli::Remote remote(server);
      return siloflow::cli::jobs_command(remote, jobs_state, jobs_mine, jobs_json);
    }
    if (cancel->parsed()) {
      siloflow::cli::Remote remote(server);
      return siloflow::cli::cancel_command(remote, cancel_jobs);
    }
  } catch (const siloflow::cli::UsageError& e) {
    std::fprintf(stderr, "siloflow %s: %s\n", command.c_str(), e.what());
    return kExitUsage;
  } catch (const siloflow::cli::CommandError& e) {
    std::fprintf(stderr, "siloflow %s: %s\n", command.c_str(), e.what());
    return e.exit_code;
  } catch (const siloflow::storage::StoreError& e) {
    std::fprintf(stderr, "siloflow %s: %s\n", command.c_str(), e.what());
    return 1;
  }
  return kExitUsage;
}
