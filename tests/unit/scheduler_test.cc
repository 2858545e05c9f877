// The server's scheduler on a fake clock: a lease that its worker stops renewing expires exactly
// when the sync interval and the grace period have passed, the job goes back to the queue with
// its attempt counted, and after max_attempts lost leases it fails with the reason. No sleeping
// on lease times: the clock is the test's.
#include <gtest/gtest.h>

#include <atomic>
#include <future>

#include "server/service.h"
#include "tests/unit/temp_store.h"

namespace siloflow::server {
namespace {

class Scheduler : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = siloflow::testing::temp_store_path("siloflow_scheduler_");
    config_.clock_ms = [this] { return now_.load(); };
    state_ = std::make_unique<SiloflowState>(path_, TokenTable{}, config_);
  }
  void TearDown() override {
    state_.reset();
    siloflow::testing::remove_store_files(path_);
  }
  // Runs `f` on the executor's thread, where the store lives, and waits for it.
  template <typename F>
  void on_executor(F f) {
    std::promise<void> done;
    state_->executor().post([&] {
      f();
      done.set_value();
    });
    done.get_future().wait();
  }
  storage::JobRow job(std::int64_t id) {
    storage::JobRow out;
    on_executor([&] { out = *state_->queue().get(id); });
    return out;
  }
  std::int64_t lease_ms() const { return config_.sync_interval_ms + config_.lease_grace_ms; }

  std::string path_;
  std::atomic<std::int64_t> now_{1'000'000};
  ServiceConfig config_;
  std::unique_ptr<SiloflowState> state_;
};

TEST_F(Scheduler, ALostLeaseExpiresOnTheClockAndRequeuesThenFails) {
  std::int64_t id = 0;
  on_executor([&] {
    storage::NewJob j;
    j.job_key = "k1", j.owner = "ana", j.spec = v1::JobSpec().SerializeAsString();
    id = state_->queue().submit(j).job.id;
  });
  for (int attempt = 1; attempt <= config_.max_attempts; ++attempt) {
    SCOPED_TRACE(attempt);
    bool leased = false;
    on_executor([&] {
      v1::SyncResponse response;
      leased = state_->lease_for("w1", &response).has_value();
    });
    ASSERT_TRUE(leased);
    EXPECT_EQ(job(id).state, v1::JOB_STATE_LEASED);
    EXPECT_EQ(job(id).attempts, attempt);
    // One millisecond inside the lease: the tick keeps it.
    now_ += lease_ms() - 1;
    on_executor([&] { state_->tick(); });
    EXPECT_EQ(job(id).state, v1::JOB_STATE_LEASED);
    // Past it: back to the queue, or failed after the last attempt.
    now_ += 2;
    on_executor([&] { state_->tick(); });
    const auto after = job(id);
    if (attempt < config_.max_attempts) {
      EXPECT_EQ(after.state, v1::JOB_STATE_QUEUED) << after.message;
      EXPECT_NE(after.message.find("lease expired on worker w1; requeued"), std::string::npos)
          << after.message;
    } else {
      EXPECT_EQ(after.state, v1::JOB_STATE_FAILED);
      EXPECT_NE(after.message.find("lost 3 times"), std::string::npos) << after.message;
    }
  }
}

// A server that restarts while a worker holds a lease: the worker, backing off, comes back later
// than the lease's few seconds. The restarted server gives the lease restart_grace_ms; a renewal
// inside it keeps the job where it runs, and a lease that expires all the same is requeued with
// its attempt given back, because the server lost it, not the worker.
TEST_F(Scheduler, ARestartedServerGivesLeasesAGraceAndCountsNoAttemptLostToIt) {
  std::int64_t kept = 0, lost = 0;
  std::string kept_lease;
  on_executor([&] {
    for (auto* id : {&kept, &lost}) {
      storage::NewJob j;
      j.job_key = "k" + std::to_string(id == &kept), j.owner = "ana";
      j.spec = v1::JobSpec().SerializeAsString();
      *id = state_->queue().submit(j).job.id;
      v1::SyncResponse response;
      ASSERT_TRUE(state_->lease_for("w1", &response));
      if (id == &kept) kept_lease = response.execute(0).lease().lease_id();
    }
  });
  ASSERT_EQ(job(kept).attempts, 1);
  // The server goes away for 4 s, longer than a lease; then it starts again on the same store.
  state_.reset();
  now_ += 4000;
  ASSERT_GT(4000, lease_ms());
  state_ = std::make_unique<SiloflowState>(path_, TokenTable{}, config_);
  on_executor([&] { state_->tick(); });
  EXPECT_EQ(job(kept).state, v1::JOB_STATE_LEASED) << "expired at once after the restart";
  EXPECT_EQ(job(lost).state, v1::JOB_STATE_LEASED);
  // One worker comes back within the grace and renews; the other never does.
  on_executor([&] {
    ASSERT_TRUE(state_->queue().renew(kept_lease, now_, lease_ms()));
    state_->lease_renewed(kept_lease);
  });
  now_ += config_.restart_grace_ms + 1;
  on_executor([&] { state_->tick(); });
  const auto requeued = job(lost);
  EXPECT_EQ(requeued.state, v1::JOB_STATE_QUEUED);
  EXPECT_EQ(requeued.attempts, 0) << "a lease lost to the restart must not count";
  EXPECT_NE(requeued.message.find("after the server's outage"), std::string::npos)
      << requeued.message;
  // The renewed lease is an ordinary one again: it expired here too (not renewed since), and
  // that loss is the worker's, counted.
  const auto after = job(kept);
  EXPECT_EQ(after.state, v1::JOB_STATE_QUEUED);
  EXPECT_EQ(after.attempts, 1);
  EXPECT_NE(after.message.find("lease expired on worker w1"), std::string::npos) << after.message;
}

}  // namespace
}  // namespace siloflow::server
