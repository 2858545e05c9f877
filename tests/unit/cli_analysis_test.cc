// `siloflow export`, `fit` and `plot` on a store filled by four real (tiny) embedded runs. One
// test body, so that the runs are made once per process (ctest starts one process per test).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/cli_runner.h"

namespace {

namespace fs = std::filesystem;

using Outcome = siloflow::testing::CliOutcome;

Outcome cli(const std::string& args) {
  return siloflow::testing::run_siloflow(args);
}

class CliAnalysis : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("siloflow_analysis_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    db_ = (dir_ / "runs.sqlite").string();
    for (const char* r : {"0.3cm", "0.35cm", "0.4cm", "0.45cm"}) {
      const auto o =
          cli(std::string("run --width 3cm --beads 500 --reinject --blocks 4 --skip-blocks 1 "
                          "--settle-time 0.05s --quiet --threads 2 --db ") +
              db_ + " --radius " + r);
      ASSERT_EQ(o.status, 0) << o.out;
    }
    // A run of the same group that measures nothing (stopped 10 ms after the opening): the fits
    // must leave it out, and the text must not put its radius against another run's numbers.
    const auto unmeasured =
        cli("run --width 3cm --beads 500 --reinject --radius 0.325cm --max-time 0.01s "
            "--settle-time 0.05s --quiet --threads 2 --db " +
            db_);
    ASSERT_EQ(unmeasured.status, 1) << unmeasured.out;  // ended by the time limit
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
  static std::string db_;
};

fs::path CliAnalysis::dir_;
std::string CliAnalysis::db_;

void every_plot_is_a_real_png(const fs::path& dir_, const std::string& db_) {
  for (const char* kind : {"flow-rate", "profiles", "centre", "wall-friction", "fluctuations"}) {
    const auto png = dir_ / (std::string(kind) + ".png");
    const auto o = cli(std::string("plot ") + kind + " --db " + db_ + " --out " + png.string());
    ASSERT_EQ(o.status, 0) << kind << ": " << o.out;
    std::ifstream in(png, std::ios::binary);
    std::string head(8, '\0');
    in.read(head.data(), 8);
    EXPECT_EQ(head, std::string("\x89PNG\r\n\x1a\n", 8)) << kind;
    EXPECT_GT(fs::file_size(png), 10000u) << kind << ": a figure, not an empty frame";
  }
}

void export_round_trips_the_store(const fs::path& dir_, const std::string& db_) {
  const auto csv = cli("export --db " + db_ + " --what runs --format csv");
  ASSERT_EQ(csv.status, 0) << csv.out;
  std::istringstream lines(csv.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("run_id,job_key,created_at,owner,state,hopper_angle_deg,", 0), 0u);
  int rows = 0;
  for (std::string l; std::getline(lines, l);) rows += !l.empty();
  EXPECT_EQ(rows, 5);  // CSV rows = runs in the store
  const auto json = nlohmann::json::parse(cli("export --db " + db_ + " --format json").out);
  ASSERT_EQ(json.size(), 5u);
  EXPECT_EQ(json[4]["state"], "time_limit");
  EXPECT_TRUE(json[4]["flow_rate_mean_beads_per_s"].is_null());
  EXPECT_DOUBLE_EQ(json[0]["orifice_radius_cm"].get<double>(), 0.3);
  const auto blocks =
      cli("export --db " + db_ + " --what blocks --out " + (dir_ / "blocks.csv").string());
  ASSERT_EQ(blocks.status, 0);
  std::ifstream in(dir_ / "blocks.csv");
  int block_rows = -1;  // the header
  for (std::string l; std::getline(in, l);) ++block_rows;
  EXPECT_EQ(block_rows, 16);  // 4 runs × 4 blocks, and none from the unmeasured run
  const auto crossings = cli("export --db " + db_ + " --what crossings --radius 0.3cm");
  EXPECT_EQ(crossings.out.rfind("run_id,t_s,x_cm,vx_cm_s,vz_cm_s\n", 0), 0u);
}

void fits_across_the_runs(const std::string& db_) {
  const auto o = cli("fit --db " + db_ + " --json");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto groups = nlohmann::json::parse(o.out);
  ASSERT_EQ(groups.size(), 1u);  // one (β, ε, μ_w, d)
  const auto& g = groups[0];
  ASSERT_TRUE(g["gamma"].is_object()) << g.dump();
  // v_c ≈ sqrt(2 γ g R) with γ of order one (the paper: 0.98 to 1.18).
  EXPECT_GT(g["gamma"]["value"].get<double>(), 0.5);
  EXPECT_LT(g["gamma"]["value"].get<double>(), 3.0);
  EXPECT_EQ(g["run_ids"].size(), 5u);  // every run of the group
  ASSERT_EQ(g["runs"].size(), 4u);     // those with a flow rate and profile fits
  std::vector<double> radii;
  for (const auto& r : g["runs"]) radii.push_back(r["orifice_radius_cm"].get<double>());
  EXPECT_EQ(radii, (std::vector<double>{0.3, 0.35, 0.4, 0.45}));  // in order of R, 0.325 left out
  // The text gives the same rows as the JSON: run, R, measured and predicted Q, ratio.
  const auto text = cli("fit --db " + db_).out;
  EXPECT_NE(text.find("5 runs, 4 with profile fits, R = 0.3 .. 0.45 cm"), std::string::npos)
      << text;
  for (const auto& r : g["runs"]) {
    // The law's prediction needs phi_inf, which four tiny beds may not fix: "-" then.
    char predicted[32] = "-", ratio[32] = "-";
    if (r.contains("predicted_beads_per_s")) {
      std::snprintf(predicted, sizeof predicted, "%.0f", r["predicted_beads_per_s"].get<double>());
      std::snprintf(ratio, sizeof ratio, "%.3f", r["ratio"].get<double>());
    }
    char row[160];
    std::snprintf(row, sizeof row, "%8lld %8.3f %14.0f %14s %7s",
                  static_cast<long long>(r["run_id"].get<std::int64_t>()),
                  r["orifice_radius_cm"].get<double>(), r["measured_beads_per_s"].get<double>(),
                  predicted, ratio);
    EXPECT_NE(text.find(row), std::string::npos) << row << "\n" << text;
    // Q is measured: of order a thousand beads/s through these 3-4.5 mm orifices.
    EXPECT_GT(r["measured_beads_per_s"].get<double>(), 100.0);
  }
  EXPECT_EQ(text.find("   0.325 "), std::string::npos) << "the unmeasured run has no row\n" << text;
}

void usage_errors(const std::string& db_) {
  const auto kind = cli("plot histogram --db " + db_ + " --out x.png");
  EXPECT_EQ(kind.status, 2);
  EXPECT_EQ(kind.out,
            "siloflow plot: 'histogram' is not a plot (flow-rate, profiles, centre, "
            "wall-friction, fluctuations)\n");
  EXPECT_EQ(cli("export --db " + db_ + " --format xml").status, 2);
  EXPECT_EQ(cli("export --db " + db_ + " --what everything").status, 2);
}

TEST_F(CliAnalysis, PlotsExportsAndFitsOfRealRuns) {
  {
    SCOPED_TRACE("plot: every kind is a real PNG");
    every_plot_is_a_real_png(dir_, db_);
  }
  {
    SCOPED_TRACE("export: round trip");
    export_round_trips_the_store(dir_, db_);
  }
  {
    SCOPED_TRACE("fit across the runs");
    fits_across_the_runs(db_);
  }
  {
    SCOPED_TRACE("usage errors");
    usage_errors(db_);
  }
}

}  // namespace
