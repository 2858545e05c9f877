// siloflow: the command line. `siloflow run` simulates one discharge in this process.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include "client/progress_display.h"
#include "client/query_commands.h"
#include "client/run_options.h"
#include "client/units.h"
#include "worker/dem/simulation.h"
#include "worker/run/discharge.h"
#include "worker/run/run_record.h"
#include "worker/run/run_report.h"

namespace {

constexpr int kExitUsage = 2;

struct StoreChoice {
  std::string db;  // empty: the per-user default
  bool store = true;
};

int run_command(const siloflow::cli::RunOptions& options, int threads, bool json, bool quiet,
                const StoreChoice& where) {
  using namespace siloflow;
  const run::DischargeSpec spec = options.resolve();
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
  run::DischargeResult result;
  try {
    result = run::run_discharge(spec, threads, &progress);
  } catch (const dem::SimulationError& e) {
    progress.finish();
    std::fprintf(stderr, "siloflow run: the simulation failed: %s\n", e.what());
    return 1;
  }
  progress.finish();
  auto summary = report::run_report_json(spec, result);
  if (store) {
    const auto id = store->insert(report::run_record_from_report(summary, report::current_user()));
    summary["run_id"] = id;
    summary["store"] = store->path();
    if (!quiet)
      std::fprintf(stderr, "stored as run %lld in %s\n", static_cast<long long>(id),
                   store->path().c_str());
  }
  if (json) {
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << report::run_report_text(spec, result);
  }
  return result.end == run::DischargeEnd::kMeasured ? 0 : 1;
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

  siloflow::cli::QueryOptions query;
  CLI::App* runs = app.add_subcommand("runs", "List stored runs as a table (or --json, --csv)");
  query.add_filters(*runs);
  query.add_store(*runs);
  runs->add_flag("--json", query.json, "An array of runs as JSON")->group("Output");
  runs->add_flag("--csv", query.csv, "CSV with a header that names units")->group("Output");
  runs->footer("Example: siloflow runs --local --radius 0.5cm..1cm --wall-friction 0.23");
  std::int64_t run_id = 0;
  CLI::App* show = app.add_subcommand("show", "Every parameter and result of one stored run");
  show->add_option("RUN", run_id, "The run's id (see siloflow runs)")->required();
  query.add_store(*show);
  show->add_flag("--json", query.json, "The whole run as one JSON object")->group("Output");
  show->footer("Example: siloflow show 12 --local --json");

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
  const char* command = run->parsed() ? "run" : runs->parsed() ? "runs" : "show";
  try {
    if (run->parsed()) return run_command(run_options, threads, json, quiet, where);
    if (runs->parsed()) return siloflow::cli::runs_command(query);
    if (show->parsed()) return siloflow::cli::show_command(run_id, query);
  } catch (const siloflow::cli::UsageError& e) {
    std::fprintf(stderr, "siloflow %s: %s\n", command, e.what());
    return kExitUsage;
  } catch (const siloflow::storage::StoreError& e) {
    std::fprintf(stderr, "siloflow %s: %s\n", command, e.what());
    return 1;
  }
  return kExitUsage;
}
