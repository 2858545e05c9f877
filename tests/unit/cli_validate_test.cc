// `siloflow validate --scale tiny`: the whole pipeline on a few very short runs. The report must
// have every claim with a verdict, every study's section, its figures as real PNGs, and a second
// validation in the same folder must take every run from the store.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/unit/cli_runner.h"

namespace {

namespace fs = std::filesystem;

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// The claim's row of the report's table, ending in a verdict. Plain string search: GCC 12 warns
// (falsely) inside std::regex's capture groups at -O1 with sanitizers.
bool has_verdict_row(const std::string& report, const std::string& claim) {
  const auto start = report.find("\n| " + claim + " |");
  if (start == std::string::npos) return false;
  const std::string row = report.substr(start + 1, report.find('\n', start + 1) - start - 1);
  for (const char* verdict : {"pass", "fail", "not resolved", "not run"}) {
    const std::string end = std::string("| **") + verdict + "** |";
    if (row.size() >= end.size() && row.compare(row.size() - end.size(), end.size(), end) == 0)
      return true;
  }
  return false;
}

TEST(CliValidate, TinyWritesAWholeReportAndResumesFromItsStore) {
  const fs::path dir =
      fs::temp_directory_path() / ("siloflow_validate_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string args = "validate --scale tiny --threads 2 --quiet --out " + dir.string();
  const auto first = siloflow::testing::run_siloflow(args);
  ASSERT_EQ(first.status, 0) << first.out;  // tiny: 0 whatever the verdicts
  const std::string report = file_text(dir / "REPORT.md");
  EXPECT_NE(report.find("**Not meaningful:**"), std::string::npos);
  for (const char* claim :
       {"fig2b.pearson", "fig2b.exponent", "fig2b.hopper_slower", "fig2b.steep_hopper",
        "fig5.gamma", "fig5.phi_inf", "fig6.gaussian", "fig6.uncorrelated", "fig6.edges",
        "fig7.friction", "fig7.gap", "fig8.mu0", "fig8.moderate", "fig8.high", "naive2d", "peers",
        "width"}) {
    EXPECT_TRUE(has_verdict_row(report, claim)) << claim << " has no row with a verdict";
  }
  for (const char* section :
       {"## Steady flow", "## Fig. 2b and 5", "## Fig. 6", "## Figs. 7 and 8", "## The naive"})
    EXPECT_NE(report.find(section), std::string::npos) << section;
  for (const char* png : {"fig2b-flow-rate.png", "fig5-centre.png", "fig6-fluctuations.png",
                          "fig7-wall-friction.png", "fig8-profiles-mu0.png"}) {
    EXPECT_EQ(file_text(dir / png).substr(0, 4), "\x89PNG") << png;
    EXPECT_NE(report.find(std::string("](") + png + ")"), std::string::npos) << png;
  }
  // 15 points with seed 1, of which two are the same work as another study's; then the points
  // of the claims not resolved again with seed 2 (at tiny some always are: 20-bead blocks).
  const auto at = report.find("Runs: ");
  ASSERT_NE(at, std::string::npos) << report.substr(0, 600);
  int points = 0, repeated = 0, simulated = 0, taken = 0;
  ASSERT_EQ(std::sscanf(report.c_str() + at,
                        "Runs: %d points (15 with seed 1, %d repeated with further seeds for "
                        "claims not resolved), %d simulated now, %d taken from the store",
                        &points, &repeated, &simulated, &taken),
            4)
      << report.substr(at, 300);
  EXPECT_EQ(points, 15 + repeated);
  EXPECT_GT(repeated, 0);
  EXPECT_EQ(simulated + taken, points);
  EXPECT_GE(taken, 2);  // the shared points at least
  EXPECT_NE(report.find(", seed 2 |"), std::string::npos) << "no repeated point in a runs table";
  EXPECT_NE(report.find(" seeds)"), std::string::npos) << "no claim says it pooled seeds";
  EXPECT_EQ(report.find("the simulation failed"), std::string::npos);

  // A second validation reuses every run, the repeated ones included, and so repeats the same.
  const auto again = siloflow::testing::run_siloflow(args);
  ASSERT_EQ(again.status, 0) << again.out;
  const std::string second = file_text(dir / "REPORT.md");
  EXPECT_NE(
      second.find(std::to_string(points) + " points (15 with seed 1, " + std::to_string(repeated) +
                  " repeated with further seeds for claims not "
                  "resolved), 0 simulated now, " +
                  std::to_string(points) + " taken from the store"),
      std::string::npos)
      << second.substr(0, 600);

  // --report-only simulates nothing: over the whole store it writes the same report, repeats
  // included; from a store with no runs, every point is not run yet and every claim not run;
  // without a store it refuses.
  const auto whole = siloflow::testing::run_siloflow(args + " --report-only");
  ASSERT_EQ(whole.status, 0) << whole.out;
  const std::string same = file_text(dir / "REPORT.md");
  EXPECT_NE(
      same.find(std::to_string(points) + " points (15 with seed 1, " + std::to_string(repeated) +
                " repeated with further seeds for claims not resolved), 0 simulated now, " +
                std::to_string(points) + " taken from the store"),
      std::string::npos)
      << same.substr(0, 600);
  EXPECT_EQ(same.find("**Interim:**"), std::string::npos);
  const fs::path empty = dir / "empty.sqlite";
  std::ofstream(empty).close();  // an empty file is an empty SQLite database
  const auto interim =
      siloflow::testing::run_siloflow("validate --scale tiny --quiet --report-only --out " +
                                      (dir / "interim").string() + " --db " + empty.string());
  ASSERT_EQ(interim.status, 0) << interim.out;
  const std::string partial = file_text(dir / "interim" / "REPORT.md");
  EXPECT_NE(partial.find("0 simulated now, 0 taken from the store " + empty.string() +
                         ", 0 failed, 15 not run yet (--report-only)"),
            std::string::npos)
      << partial.substr(0, 600);
  EXPECT_NE(partial.find("| no run in the store yet |"), std::string::npos);
  EXPECT_NE(partial.find("**Interim:** 15 points have no run yet."), std::string::npos);
  EXPECT_NE(partial.find("0 pass, 0 fail, 0 not resolved, 17 not run."), std::string::npos);
  const auto refused = siloflow::testing::run_siloflow(
      "validate --scale tiny --quiet --report-only --out " + (dir / "nothing").string());
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.out.find("--report-only: no store at"), std::string::npos) << refused.out;
  fs::remove_all(dir);
}

}  // namespace
