// `siloflow runs` and `siloflow show` against a store filled with known runs: golden table, CSV and
// JSON, and the usage errors of the filters.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/unit/cli_runner.h"
#include "tests/unit/temp_store.h"

#include <vector>
#include "storage/run_store.h"

namespace {

using Outcome = siloflow::testing::CliOutcome;

Outcome cli(const std::string& args) {
  return siloflow::testing::run_siloflow(args);
}

class CliQuery : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = siloflow::testing::temp_store_path("siloflow_cli_");
    siloflow::storage::RunStore store(db_);
    store.insert(report(0.0, 1.0, 1.1, 0.23, 6887.2, 827.7, "measured"), "k1", "ana");
    store.insert(report(30.0, 0.25, 1.15, 0.4, 0.0, 0.0, "clogged"), "k2", "ana");
  }
  void TearDown() override { siloflow::testing::remove_store_files(db_); }
  static siloflow::v1::RunReport report(double beta, double r, double gap, double mu, double q,
                                        double sd, const char* state) {
    siloflow::v1::RunReport rep;
    rep.set_engine_version("0.1.0");
    rep.set_seed(12345);
    auto* p = rep.mutable_parameters();
    p->set_hopper_angle_deg(beta), p->set_orifice_radius_cm(r), p->set_gap_over_d(gap);
    p->set_plate_friction(mu), p->set_width_cm(10), p->set_diameter_cm(0.1);
    rep.set_beads_initial(7979);
    rep.mutable_discharge()->set_ended_by(state);
    if (q > 0) {
      auto* flow = rep.mutable_flow_rate();
      flow->set_mean_beads_per_s(q), flow->set_std_beads_per_s(sd);
      flow->add_blocks()->set_rate_beads_per_s(q);
      auto* fit = rep.mutable_fit();
      fit->mutable_a()->set_value(0.41), fit->mutable_b()->set_value(0.21);
      fit->mutable_phi_c()->set_value(0.688), fit->mutable_v_c_cm_s()->set_value(45.34);
    }
    return rep;
  }
  std::string db_;
};

// The width, bead count and seed are in the table: two runs at the same (β, R, ε, μ_w) from
// different silos must not look like one run measured twice.
TEST_F(CliQuery, TableIsAlignedWithUnits) {
  const auto o = cli("runs --db " + db_);
  EXPECT_EQ(o.status, 0);
  EXPECT_EQ(o.out,
            "   id  beta      R   gap  mu_w     W   beads   seed      Q (beads/s)      a      b "
            "phi_c    v_c  state\n"
            "        deg     cm     d          cm                     mean +- std              "
            "         cm/s\n"
            "    1   0.0  1.000 1.100 0.230  10.0    7979  12345      6887 +- 828  0.410  0.210 "
            "0.688   45.3  measured\n"
            "    2  30.0  0.250 1.150 0.400  10.0    7979  12345                -      -      - "
            "    -      -  clogged\n");
}

// One name per quantity: the CSV header and the JSON keys are the store's columns
// (RunSummary's fields), with nulls for what a run lacks.
TEST_F(CliQuery, CsvAndJsonForMachines) {
  const auto csv = cli("runs --db " + db_ + " --csv --beta 30");
  const auto header = csv.out.substr(0, csv.out.find('\n'));
  EXPECT_EQ(header,
            "run_id,job_key,created_at,owner,state,hopper_angle_deg,orifice_radius_cm,gap_over_d,"
            "plate_friction,width_cm,diameter_cm,bead_count,reinject,seed,engine_version,"
            "flow_rate_mean_beads_per_s,flow_rate_std_beads_per_s,flow_rate_sem_beads_per_s,"
            "flow_rate_mass_g_per_s,blocks_measured,a,b,phi_c,v_c_cm_s,j_c_cm_s,flow_rate_drift,"
            "flow_rate_drift_error,steady_flow");
  EXPECT_NE(csv.out.find("\n2,k2,"), std::string::npos) << csv.out;
  EXPECT_NE(csv.out.find(",clogged,30,0.25,1.15,0.4,10,0.1,7979,false,12345,0.1.0,,,,,0,,,,,,,,\n"),
            std::string::npos)
      << csv.out;
  const auto json = cli("runs --db " + db_ + " --json --radius 5mm..2cm --wall-friction 0.23");
  const auto runs = nlohmann::json::parse(json.out);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["run_id"], 1);
  EXPECT_EQ(runs[0]["state"], "measured");
  EXPECT_EQ(runs[0]["width_cm"], 10.0);
  EXPECT_EQ(runs[0]["bead_count"], 7979);
  EXPECT_EQ(runs[0]["seed"], 12345);
  EXPECT_DOUBLE_EQ(runs[0]["flow_rate_mean_beads_per_s"].get<double>(), 6887.2);
  EXPECT_TRUE(runs[0]["j_c_cm_s"].is_null());
  const auto one = nlohmann::json::parse(cli("show 1 --db " + db_ + " --json").out);
  EXPECT_EQ(one["summary"]["seed"], 12345);
  EXPECT_EQ(one["report"]["parameters"]["orifice_radius_cm"], 1.0);
  EXPECT_EQ(one["report"]["fit"]["v_c_cm_s"]["value"], 45.34);
}

// A radius in d means the filter's bead: the paper's 0.1 cm unless --diameter says otherwise.
TEST_F(CliQuery, ALengthInDiametersUsesTheFiltersBead) {
  auto ids = [&](const std::string& args) {
    std::vector<int> out;
    for (const auto& r : nlohmann::json::parse(cli("runs --json --db " + db_ + " " + args).out)) {
      out.push_back(r["run_id"].get<int>());
    }
    return out;
  };
  EXPECT_EQ(ids("--radius 10d"), std::vector<int>{1});
  EXPECT_EQ(ids("--radius 5d --diameter 2mm"), std::vector<int>{1});
  EXPECT_EQ(ids("--radius 5d"), std::vector<int>{});
  const auto bad = cli("runs --db " + db_ + " --diameter 3d");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--diameter: give a positive length"), std::string::npos) << bad.out;
}

TEST_F(CliQuery, FilterMistakesAreUsageErrors) {
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c : {
           Case{"--radius 2cm..1cm",
                "siloflow runs: --radius: the range '2cm..1cm' is inverted (its low end is above "
                "its high end)\n"},
           Case{"--radius ..1cm",
                "siloflow runs: --radius: the range '..1cm' is missing an end "
                "(write LOW..HIGH, e.g. 1cm..2.5cm)\n"},
           Case{"--gap 1.1x",
                "siloflow runs: --gap: unknown unit 'x' in '1.1x' (expected a "
                "length such as 1cm, 10mm, 0.01m or 1.10d (bead diameters))\n"},
       }) {
    const auto o = cli(std::string("runs --db ") + db_ + " " + c.args);
    EXPECT_EQ(o.status, 2) << c.args;
    EXPECT_EQ(o.out, c.message);
  }
  EXPECT_EQ(cli("show 99 --db " + db_).status, 1);
  EXPECT_EQ(cli("runs --db " + db_ + " --bogus").status, 2);
}

TEST(CliConfig, FlagsThenEnvironmentThenConfigFile) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("siloflow_config_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "siloflow");
  std::ofstream(dir / "siloflow" / "config.toml")
      << "server = \"lab:7421\"\ntoken = \"secret-token\"\n";
  const std::string env =
      "env -u SILOFLOW_SERVER -u SILOFLOW_TOKEN XDG_CONFIG_HOME=" + dir.string();
  auto run = [&](const std::string& args) {
    return siloflow::testing::run_siloflow(args, env).out;
  };
  const auto from_file = run("config");
  EXPECT_NE(
      from_file.find("server      lab:7421   from " + (dir / "siloflow" / "config.toml").string()),
      std::string::npos)
      << from_file;
  EXPECT_NE(from_file.find("token       sec********"), std::string::npos) << from_file;
  EXPECT_EQ(from_file.find("secret-token"), std::string::npos) << "the token must be masked";
  const auto flag = run("config --server other:1");
  EXPECT_NE(flag.find("server      other:1   from command line"), std::string::npos) << flag;
  std::filesystem::remove_all(dir);
}

}  // namespace
