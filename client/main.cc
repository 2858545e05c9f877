// siloflow: the command line. `siloflow run` simulates one discharge in this process.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <thread>

#include "client/progress_display.h"
#include "client/run_options.h"
#include "client/run_report.h"
#include "client/units.h"
#include "worker/dem/simulation.h"
#include "worker/run/discharge.h"

namespace {

constexpr int kExitUsage = 2;

int run_command(const siloflow::cli::RunOptions& options, int threads, bool json, bool quiet) {
  using namespace siloflow;
  const run::DischargeSpec spec = options.resolve();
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
  if (json) {
    std::cout << cli::run_report_json(spec, result).dump(2) << "\n";
  } else {
    std::cout << cli::run_report_text(spec, result);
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
  run->footer(
      "Example: siloflow run --width 8cm --radius 0.75cm --beads 2000 --reinject --blocks 16");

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
  try {
    if (run->parsed()) return run_command(run_options, threads, json, quiet);
  } catch (const siloflow::cli::UsageError& e) {
    std::fprintf(stderr, "siloflow run: %s\n", e.what());
    return kExitUsage;
  }
  return kExitUsage;
}
