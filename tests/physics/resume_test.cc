// A whole discharge resumed from a checkpoint (in settling or in the flow, with another thread
// count) ends with bitwise the uninterrupted run's result; the checkpoint of another spec is
// refused. Seconds of simulation each, so with the physics tests, out of the sanitizer build.
#include <gtest/gtest.h>

#include "core/dem/lattice_fill.h"
#include "core/dem/state_codec.h"
#include "core/protocol/discharge.h"

namespace siloflow {
namespace {

protocol::DischargeSpec small_discharge() {
  protocol::DischargeSpec spec;
  spec.simulation.silo.width_cm = 3.0;
  spec.simulation.silo.orifice_radius_cm = 0.4;
  spec.simulation.silo.hopper_angle_deg = 30.0;
  spec.simulation.numerics.reinject = true;
  spec.simulation.seed = 11;
  spec.fill.bead_count = 500;
  spec.fill.seed = 11;
  spec.settle.max_time_s = 0.05;
  spec.flow.beads_per_block = 40;  // small blocks: a short run still measures several
  spec.flow.skip_blocks = 1;
  spec.flow.blocks = 4;
  return spec;
}

// Keeps every checkpoint offered, and can stop the run after the n-th one, as a killed worker does.
class Recorder : public protocol::DischargeObserver {
 public:
  explicit Recorder(int stop_after = -1) : stop_after_(stop_after) {}
  bool checkpoint_due() override { return true; }
  void on_checkpoint(protocol::Checkpoint c) override { checkpoints.push_back(std::move(c)); }
  bool cancel_requested() override {
    return stop_after_ >= 0 && static_cast<int>(checkpoints.size()) > stop_after_;
  }
  std::vector<protocol::Checkpoint> checkpoints;

 private:
  int stop_after_;
};

void expect_same_result(const protocol::DischargeResult& a, const protocol::DischargeResult& b) {
  ASSERT_EQ(a.flow.blocks.size(), b.flow.blocks.size());
  for (std::size_t k = 0; k < a.flow.blocks.size(); ++k) {
    EXPECT_EQ(a.flow.blocks[k].rate_beads_per_s, b.flow.blocks[k].rate_beads_per_s) << k;
    EXPECT_EQ(a.flow.blocks[k].t_end_s, b.flow.blocks[k].t_end_s) << k;
  }
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.crossings, b.crossings);
  EXPECT_EQ(a.settle_time_s, b.settle_time_s);
  EXPECT_EQ(a.settle_max_bead_speed_cm_s, b.settle_max_bead_speed_cm_s);
  EXPECT_EQ(a.profiles.frames, b.profiles.frames);
  EXPECT_EQ(a.profiles.occupancy_phi, b.profiles.occupancy_phi);
  EXPECT_EQ(a.profiles.vz_cm_s, b.profiles.vz_cm_s);
  ASSERT_EQ(a.velocity_fit.has_value(), b.velocity_fit.has_value());
  if (a.velocity_fit) {
    EXPECT_EQ(a.velocity_fit->centre.value, b.velocity_fit->centre.value);
  }
}

TEST(DischargeResume, ADischargeResumedInSettlingOrInFlowEndsWithTheUninterruptedResult) {
  const auto spec = small_discharge();
  Recorder all;
  const auto reference = protocol::run_discharge(spec, 1, &all);
  ASSERT_EQ(reference.end, protocol::DischargeEnd::kMeasured);
  std::size_t settling = 0, discharging = 0;
  for (std::size_t k = 0; k < all.checkpoints.size(); ++k) {
    const auto phase = all.checkpoints[k].phase;
    if (phase == protocol::Phase::kSettling && settling == 0) settling = k + 1;
    if (phase == protocol::Phase::kDischarging) discharging = k;
  }
  ASSERT_GT(settling, 0u);
  ASSERT_GT(discharging, 0u);
  // The last checkpoint of the flow is deep in the measurement window, with blocks measured.
  for (const std::size_t k : {settling, discharging}) {
    SCOPED_TRACE(k);
    const auto resumed = protocol::run_discharge(spec, 2, nullptr, all.checkpoints[k].state);
    EXPECT_EQ(resumed.end, reference.end);
    expect_same_result(reference, resumed);
  }
}

TEST(DischargeResume, AnInterruptedRunsLastCheckpointResumesIt) {
  const auto spec = small_discharge();
  const auto reference = protocol::run_discharge(spec, 1);
  Recorder killed(30);  // stops after its 31st checkpoint, as a lost worker would
  const auto cut = protocol::run_discharge(spec, 1, &killed);
  ASSERT_EQ(cut.end, protocol::DischargeEnd::kCancelled);
  const auto resumed = protocol::run_discharge(spec, 1, nullptr, killed.checkpoints.back().state);
  expect_same_result(reference, resumed);
}

TEST(DischargeResume, ADischargeRefusesTheCheckpointOfAnotherSpec) {
  auto spec = small_discharge();
  Recorder first(2);
  protocol::run_discharge(spec, 1, &first);
  ASSERT_FALSE(first.checkpoints.empty());
  spec.flow.beads_per_block = 20;
  EXPECT_THROW(protocol::run_discharge(spec, 1, nullptr, first.checkpoints.back().state),
               dem::CheckpointError);
  spec = small_discharge();
  EXPECT_THROW(protocol::run_discharge(spec, 1, nullptr, "not a checkpoint"), dem::CheckpointError);
}

}  // namespace
}  // namespace siloflow
