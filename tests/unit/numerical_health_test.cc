// A run whose numbers go bad ends with an error that names what happened: a bead out of the silo,
// a velocity that is not a number, an overlap beyond the bound. Never a silent garbage result.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tests/unit/test_beads.h"

namespace siloflow {
namespace {

// Nine beads at rest in a row, 0.5 cm apart, one of them (id `odd_one`) given `velocity` along x
// or z: nine so that the lane kernel sees a full block and a tail. Returns advance(1)'s message.
std::string first_step_failure(std::int64_t odd_one, double vx, double vz, int threads) {
  const auto config = testing::open_space_config();
  std::vector<dem::BeadState> beads;
  for (std::int64_t k = 0; k < 9; ++k) {
    beads.push_back(testing::bead_at(k, -2.0 + 0.5 * static_cast<double>(k),
                                     testing::mid_gap_cm(config), 5.0, k == odd_one ? vx : 0.0, 0.0,
                                     k == odd_one ? vz : 0.0));
  }
  dem::Simulation sim(config, beads, threads);
  try {
    sim.advance(1);
  } catch (const dem::SimulationError& e) {
    return e.what();
  }
  return "";
}

TEST(NumericalHealth, ABeadShotOutOfTheSiloIsNamed) {
  // 1e8 cm/s for one step of ~2e-6 s: 200 cm, far past the side wall at x = 20.05 cm.
  for (const int threads : {1, 2}) {
    for (const std::int64_t id : {2, 8}) {  // inside a four-lane block, and in the tail
      SCOPED_TRACE(::testing::Message() << "bead " << id << ", " << threads << " thread(s)");
      const std::string message = first_step_failure(id, 1e8, 0.0, threads);
      EXPECT_NE(message.find("bead " + std::to_string(id) + " is at"), std::string::npos)
          << message;
      EXPECT_NE(message.find("outside the silo"), std::string::npos) << message;
      EXPECT_NE(message.find("try a smaller time step"), std::string::npos) << message;
    }
  }
}

TEST(NumericalHealth, AVelocityThatIsNotANumberIsNamed) {
  const std::string message =
      first_step_failure(5, 0.0, std::numeric_limits<double>::quiet_NaN(), 1);
  EXPECT_NE(message.find("bead 5 is at"), std::string::npos) << message;
  EXPECT_NE(message.find("not finite"), std::string::npos) << message;
}

TEST(NumericalHealth, AnOverlapBeyondTheBoundEndsTheRun) {
  // Two beads 0.5 d apart: an overlap of 0.5 d against the default bound of 0.1 d.
  const auto config = testing::open_space_config();
  const double y = testing::mid_gap_cm(config), d = config.material.diameter_cm;
  dem::Simulation sim(config,
                      {testing::bead_at(0, 0.0, y, 5.0), testing::bead_at(1, 0.5 * d, y, 5.0)}, 1);
  try {
    sim.advance(1);
    FAIL() << "an overlap of 0.5 d must end the run";
  } catch (const dem::SimulationError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("an overlap of 0.5 d exceeds the bound of 0.1 d"), std::string::npos)
        << message;
  }
}

}  // namespace
}  // namespace siloflow
