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

#include "storage/run_store.h"

namespace {

using Outcome = siloflow::testing::CliOutcome;

Outcome cli(const std::string& args) {
  return siloflow::testing::run_siloflow(args);
}

class CliQuery : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = (std::filesystem::temp_directory_path() /
           ("siloflow_cli_" + std::to_string(getpid()) + ".sqlite"))
              .string();
    std::filesystem::remove(db_);
    siloflow::storage::RunStore store(db_);
    store.insert(run(0.0, 1.0, 1.1, 0.23, 6887.2, 827.7, "measured"));
    store.insert(run(30.0, 0.25, 1.15, 0.4, 0.0, 0.0, "clogged"));
  }
  void TearDown() override {
    for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(db_ + s);
  }
  static siloflow::storage::RunRecord run(double beta, double r, double gap, double mu, double q,
                                          double sd, const char* state) {
    siloflow::storage::RunRecord rec;
    rec.job_key = "k" + std::to_string(r);
    rec.created_at = "2026-01-02T03:04:05Z";
    rec.owner = "ana";
    rec.state = state;
    rec.beta_deg = beta, rec.orifice_radius_cm = r, rec.gap_over_d = gap, rec.wall_friction = mu;
    rec.width_cm = 10, rec.bead_count = 7979, rec.seed = 12345, rec.engine_version = "0.1.0";
    if (q > 0) {
      rec.flow_rate_beads_per_s = q, rec.flow_rate_std_beads_per_s = sd;
      rec.a = 0.41, rec.b = 0.21, rec.phi_c = 0.688, rec.v_c_cm_s = 45.34;
    }
    rec.parameters_json = R"({"orifice_radius_cm":)" + std::to_string(r) + "}";
    rec.result_json = R"({"parameters":{"orifice_radius_cm":1.0},"fit":{"a":null,"b":null,)"
                      R"("phi_c":null,"v_c":null,"j_c":null}})";
    return rec;
  }
  std::string db_;
};

TEST_F(CliQuery, TableIsAlignedWithUnits) {
  const auto o = cli("runs --db " + db_);
  EXPECT_EQ(o.status, 0);
  EXPECT_EQ(o.out,
            "   id   beta       R    gap   mu_w       Q (beads/s)      a      b  phi_c      v_c  "
            "state\n"
            "         deg      cm      d                                                   cm/s\n"
            "    1    0.0   1.000  1.100  0.230       6887 +- 828  0.410  0.210  0.688     45.3  "
            "measured\n"
            "    2   30.0   0.250  1.150  0.400                 -      -      -      -        -  "
            "clogged\n");
}

TEST_F(CliQuery, CsvAndJsonForMachines) {
  const auto csv = cli("runs --db " + db_ + " --csv --beta 30");
  EXPECT_EQ(csv.out,
            "id,beta_deg,orifice_radius_cm,gap_over_d,wall_friction,flow_rate_beads_per_s,"
            "flow_rate_std_beads_per_s,a,b,phi_c,v_c_cm_s,state\n"
            "2,30,0.25,1.15,0.4,-,-,-,-,-,-,clogged\n");
  const auto json = cli("runs --db " + db_ + " --json --radius 5mm..2cm --wall-friction 0.23");
  const auto runs = nlohmann::json::parse(json.out);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["id"], 1);
  EXPECT_EQ(runs[0]["state"], "measured");
  EXPECT_DOUBLE_EQ(runs[0]["flow_rate_beads_per_s"].get<double>(), 6887.2);
  const auto one = nlohmann::json::parse(cli("show 1 --db " + db_ + " --json").out);
  EXPECT_EQ(one["seed"], 12345);
  EXPECT_EQ(one["parameters"]["orifice_radius_cm"], 1.0);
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
