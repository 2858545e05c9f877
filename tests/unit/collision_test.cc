// Binary collisions against the analytic spring–dashpot solution (docs/model.md, "Checks that need
// no paper"). The time step is t_c/1000 here so that the contact duration is resolved to 0.1 %.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/test_beads.h"

namespace siloflow {
namespace {

using testing::bead_at;

TEST(Collision, HeadOnRestitutionAndDurationMatchTheModel) {
  auto config = testing::open_space_config();
  const double tc = dem::collision_time_s(config.material);
  config.numerics.time_step_s = tc / 1000.0;
  const double y = testing::mid_gap_cm(config);
  // 20 cm/s relative speed along x, high above the floor; both fall alike, so gravity cancels.
  dem::Simulation sim(config,
                      {bead_at(0, -0.0505, y, 10.0, 10.0), bead_at(1, 0.0505, y, 10.0, -10.0)}, 1);
  const double d = config.material.diameter_cm;
  auto gap = [&] {
    const auto b = sim.beads();
    return std::hypot(b[1].x - b[0].x, b[1].y - b[0].y, b[1].z - b[0].z) - d;
  };
  while (gap() >= 0.0) sim.advance(1);
  std::int64_t contact_steps = 0;
  while (gap() < 0.0) {
    sim.advance(1);
    ++contact_steps;
  }
  const auto b = sim.beads();
  const double restitution = (b[1].vx - b[0].vx) / 20.0;
  const double duration = static_cast<double>(contact_steps) * sim.time_step_s();
  // The clamp that keeps the normal force repulsive raises e by about 2ζ² ≈ 0.2 % over the
  // unclamped 0.9, and the step resolves the duration to 0.1 %; both fit in the 0.5 % of
  // docs/model.md.
  EXPECT_NEAR(restitution, 0.9, 0.9 * 0.005);
  EXPECT_NEAR(duration, tc, tc * 0.005);
  EXPECT_NEAR(tc, 1.0013e-4, 1e-7);  // docs/model.md's t_c for the paper's beads
}

// The neighbour list is rebuilt from the positions one step back (Simulation::Impl::lagged_flags),
// so the step's own motion must be allowed for. Here the skin is so thin that each bead covers 30 %
// of half the skin in a step: a list that let a bead move half the skin before it was rebuilt
// would, for some starting distances, list the pair a step or more after the beads touch, and they
// would go on into each other unpushed. Ten starting distances a twentieth of a skin apart (the
// beads close by 0.3 skin a step) try the phases of the rebuilds against the meeting; without the
// allowance two of the ten fail.
TEST(Collision, ThePairIsListedBeforeTheBeadsTouchWhenEachStepCoversAThirdOfTheSkin) {
  auto config = testing::open_space_config();
  const double tc = dem::collision_time_s(config.material);
  config.numerics.time_step_s = tc / 1000.0;
  const double d = config.material.diameter_cm;
  const double speed_cm_s = 10.0;  // each bead, towards the other
  config.numerics.skin_over_d = 2.0 * speed_cm_s * config.numerics.time_step_s / (0.3 * d);
  const double skin = config.numerics.skin_over_d * d, y = testing::mid_gap_cm(config);
  for (int phase = 0; phase < 10; ++phase) {
    // Some forty skins apart: many rebuilds before they meet.
    const double x = 0.5 * d + (20.0 + 0.05 * phase) * skin;
    dem::Simulation sim(
        config, {bead_at(0, -x, y, 10.0, speed_cm_s), bead_at(1, x, y, 10.0, -speed_cm_s)}, 1);
    auto gap = [&] {
      const auto b = sim.beads();
      return std::hypot(b[1].x - b[0].x, b[1].y - b[0].y, b[1].z - b[0].z) - d;
    };
    // They close by 0.3 skin a step from some forty skins: they meet within some 140 steps.
    for (int step = 0; step < 1000 && gap() >= 0.0; ++step) sim.advance(1);
    ASSERT_LT(gap(), 0.0) << "phase " << phase << ": the beads never met";
    // Nothing but the pair acts along x: the step in which they first overlap has pushed them.
    const auto touching = sim.beads();
    EXPECT_GT(touching[1].vx - touching[0].vx, -2.0 * speed_cm_s) << "phase " << phase;
    EXPECT_GT(sim.neighbour_rebuilds(), 10);
  }
}

TEST(Collision, BeadOnPlateReboundsWithTheHigherWallRestitution) {
  auto config = testing::open_space_config();
  config.numerics.time_step_s = dem::collision_time_s(config.material) / 1000.0;
  const double y = testing::mid_gap_cm(config);
  dem::Simulation sim(config, {bead_at(0, 0.0, y, 10.0, 0.0, -10.0, 0.0)}, 1);
  const double r = 0.5 * config.material.diameter_cm;
  while (sim.beads()[0].y >= r) sim.advance(1);
  while (sim.beads()[0].y < r) sim.advance(1);
  const double restitution = sim.beads()[0].vy / 10.0;
  // Same absolute dashpot on an infinitely heavy wall: e = 0.9282 (peers measured 0.92763).
  const double expected = dem::wall_restitution(config.material);
  EXPECT_NEAR(expected, 0.928, 0.001);
  EXPECT_NEAR(restitution, expected, expected * 0.005);
  EXPECT_GT(restitution, 0.9 * 1.02);  // clearly above the bead–bead value
}

TEST(Collision, NormalForceIsNeverAttractive) {
  // A very soft dashpot-dominated contact would pull at the end without the clamp: here the
  // separating beads must never accelerate towards each other.
  auto config = testing::open_space_config();
  config.material.restitution = 0.3;
  config.numerics.time_step_s = dem::collision_time_s(config.material) / 1000.0;
  const double y = testing::mid_gap_cm(config);
  dem::Simulation sim(config,
                      {bead_at(0, -0.0505, y, 10.0, 10.0), bead_at(1, 0.0505, y, 10.0, -10.0)}, 1);
  double previous = -20.0;
  for (int i = 0; i < 3000; ++i) {  // the whole contact and after
    sim.advance(1);
    const auto b = sim.beads();
    const double relative = b[1].vx - b[0].vx;
    EXPECT_GE(relative, previous - 1e-12) << "attraction at step " << i;
    previous = relative;
  }
  EXPECT_GT(previous, 0.0);
}

}  // namespace
}  // namespace siloflow
