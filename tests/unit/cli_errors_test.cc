// `siloflow run` refuses bad input with exit status 2 and one line naming the option, the allowed
// range and the value given, before any simulation starts.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <ostream>
#include <string>

#include "tests/unit/cli_runner.h"

namespace {

using Outcome = siloflow::testing::CliOutcome;

Outcome run_cli(const std::string& args) {
  return siloflow::testing::run_siloflow("run --quiet " + args);
}

struct BadInput {
  const char* args;
  const char* message;  // the whole line, but for the trailing newline
  friend void PrintTo(const BadInput& b, std::ostream* os) { *os << "'" << b.args << "'"; }
};

class RunRefuses : public ::testing::TestWithParam<BadInput> {};

TEST_P(RunRefuses, WithOneLineAndStatusTwo) {
  const auto& c = GetParam();
  const Outcome o = run_cli(c.args);
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_EQ(o.out, std::string(c.message) + "\n");
}

INSTANTIATE_TEST_SUITE_P(
    InvalidInput, RunRefuses,
    ::testing::Values(
        BadInput{"--radius=-1cm",
                 "siloflow run: --radius: orifice_radius_cm must be in (0, 500] cm, got -1"},
        BadInput{"--radius 0",
                 "siloflow run: --radius: orifice_radius_cm must be in (0, 500] cm, got 0"},
        BadInput{"--radius 0.4d",
                 "siloflow run: --radius: orifice_radius_cm must be in [0.05, W/2) cm (an "
                 "orifice narrower than a bead passes none), got 0.04"},
        BadInput{"--width 4cm --radius 2cm",
                 "siloflow run: --radius: orifice_radius_cm must be in (0, 2) cm (0 < R < W/2), "
                 "got 2"},
        BadInput{"--gap 0.9d",
                 "siloflow run: --gap: gap_over_d must be in [1, 2) d (one layer: d "
                 "<= gap < 2d), got 0.9"},
        BadInput{"--gap 2d",
                 "siloflow run: --gap: gap_over_d must be in [1, 2) d (one layer: d <= "
                 "gap < 2d), got 2"},
        BadInput{"--beta 90",
                 "siloflow run: --beta: hopper_angle_deg must be in [0, 85] deg, got 90"},
        BadInput{"--beta=-5",
                 "siloflow run: --beta: hopper_angle_deg must be in [0, 85] deg, got -5"},
        BadInput{"--wall-friction=-0.1",
                 "siloflow run: --wall-friction: plate_friction must be in [0, 10], got -0.1"},
        BadInput{"--friction=-1", "siloflow run: --friction: friction must be in [0, 10], got -1"},
        BadInput{"--restitution 0",
                 "siloflow run: --restitution: restitution must be in (0, 1], "
                 "got 0"},
        BadInput{"--restitution 1.2",
                 "siloflow run: --restitution: restitution must be in (0, 1], "
                 "got 1.2"},
        BadInput{"--dt 2e-5",
                 "siloflow run: --dt: time_step_s must be in (0, 1.00135e-05] s (dt "
                 "<= t_c/10, t_c = 0.000100135 s), got 2e-05"},
        BadInput{"--width 10cm --beads 50",
                 "siloflow run: --beads: bead_count must be in [197, inf) (two full rows cover the "
                 "orifice), got 50"},
        BadInput{"--radius nan",
                 "siloflow run: --radius: 'nan' is not a length such as 1cm, 10mm, "
                 "0.01m or 1.10d (bead diameters)"},
        BadInput{"--width 1O0mm",
                 "siloflow run: --width: unknown unit 'O0mm' in '1O0mm' (expected "
                 "a length such as 1cm, 10mm, 0.01m or 1.10d (bead diameters))"},
        BadInput{"--radius 1furlong",
                 "siloflow run: --radius: unknown unit 'furlong' in '1furlong' (expected a length "
                 "such as 1cm, 10mm, 0.01m or 1.10d (bead diameters))"},
        BadInput{"--wall-friction abc", "siloflow run: --wall-friction: 'abc' is not a number"},
        // Values that once passed, or spun the check: every field has a finite range.
        BadInput{"--width 1e300",
                 "siloflow run: --width: width_cm must be in (0, 1000] cm, got 1e+300"},
        BadInput{"--dt 0", "siloflow run: --dt: time_step_s must be in (0, t_c/10] s, got 0"},
        BadInput{"--fill-height=-1cm",
                 "siloflow run: --fill-height: fill_height_cm must be positive (leave it out to "
                 "fill by --beads), got -1cm"},
        BadInput{"--fill-height 1e300",
                 "siloflow run: --fill-height: fill_height_cm must be in (0, 1000] cm, got "
                 "1e+300"},
        BadInput{"--settle-energy 5e-324",
                 "siloflow run: --settle-energy: settle_energy_per_bead_erg must be in [1e-15, 1] "
                 "erg, got 4.94066e-324"},
        BadInput{"--settle-speed 0",
                 "siloflow run: --settle-speed: settle_max_bead_speed_cm_s must be positive "
                 "(leave it out not to check the fastest bead), got 0"},
        BadInput{"--settle-speed 5000",
                 "siloflow run: --settle-speed: settle_max_bead_speed_cm_s must be in [1e-06, "
                 "1000] cm/s, got 5000"},
        BadInput{"--settle-time 1e300s",
                 "siloflow run: --settle-time: settle_max_time_s must be in [0, 100] s, got "
                 "1e+300"},
        BadInput{"--clog-time 1e300s",
                 "siloflow run: --clog-time: clog_time_s must be in (0, 100] s, got 1e+300"},
        BadInput{"--frame-interval 1e300s",
                 "siloflow run: --frame-interval: frame_interval_s must be in [1e-06, 1] s, got "
                 "1e+300"},
        BadInput{"--blocks 2147483647",
                 "siloflow run: --blocks: blocks must be in [1, 100000], got 2.14748e+09"},
        BadInput{"--block-size 2147483647",
                 "siloflow run: --block-size: beads_per_block must be in [1, 100000], got "
                 "2.14748e+09"},
        BadInput{"--skip-blocks 2147483647",
                 "siloflow run: --skip-blocks: skip_blocks must be in [0, 10000], got 2.14748e+09"},
        BadInput{"--beads 9000000000000000000",
                 "siloflow run: --beads: bead_count must be in [1, 1e+07], got 9e+18"}));

TEST(RunCli, UnknownOptionIsAUsageError) {
  const Outcome o = run_cli("--radus 1cm");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("--radus"), std::string::npos) << o.out;
}

}  // namespace
