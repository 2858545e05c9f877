// siloflow: the command line. `siloflow run` simulates one discharge in this process; the other
// subcommands talk to the lab's server or read a local store (client/subcommands.cc).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "client/subcommands.h"
#include "client/units.h"
#include "storage/sqlite_db.h"

namespace {

constexpr int kExitUsage = 2;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"siloflow: DEM simulations of quasi-2D silo and hopper discharge"};
  app.require_subcommand(1);
  app.footer("Lengths take units: 1cm, 10mm, 1.10d (bead diameters); plain numbers are CGS.");
  const auto subcommands = siloflow::cli::register_subcommands(app);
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
  for (const auto& sub : subcommands) {
    if (!sub.app->parsed()) continue;
    const char* name = sub.app->get_name().c_str();
    try {
      return sub.run();
    } catch (const siloflow::cli::UsageError& e) {
      std::fprintf(stderr, "siloflow %s: %s\n", name, e.what());
      return kExitUsage;
    } catch (const siloflow::cli::CommandError& e) {
      std::fprintf(stderr, "siloflow %s: %s\n", name, e.what());
      return e.exit_code;
    } catch (const siloflow::storage::StoreError& e) {
      std::fprintf(stderr, "siloflow %s: %s\n", name, e.what());
      return 1;
    }
  }
  return kExitUsage;
}
