// The durable job queue: idempotent and deduplicated submits, leases, expiry, finishing with a run.
#include "storage/job_queue.h"

#include <gtest/gtest.h>

#include "tests/unit/temp_store.h"

namespace siloflow::storage {
namespace {

class JobQueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = siloflow::testing::temp_store_path("siloflow_jobs_");
    store_ = std::make_unique<RunStore>(path_);
    queue_ = std::make_unique<JobQueue>(*store_);
  }
  void TearDown() override {
    queue_.reset();
    store_.reset();
    siloflow::testing::remove_store_files(path_);
  }
  static NewJob job(const std::string& key, const std::string& owner = "ana",
                    const std::string& request = "", int priority = 0) {
    return {request, key, owner, priority, "spec-bytes", "", false, ""};
  }
  std::string path_;
  std::unique_ptr<RunStore> store_;
  std::unique_ptr<JobQueue> queue_;
};

TEST_F(JobQueueTest, SameRequestIdIsOneJob) {
  const auto a = queue_->submit(job("k1", "ana", "req-1"));
  const auto b = queue_->submit(job("k1", "ana", "req-1"));
  EXPECT_EQ(a.how, SubmitOutcome::How::kCreated);
  EXPECT_EQ(b.how, SubmitOutcome::How::kRetried);
  EXPECT_EQ(a.job.id, b.job.id);
  EXPECT_EQ(queue_->list({}).size(), 1u);
}

TEST_F(JobQueueTest, ALabelIsKeptAsItsFirstSubmitterWroteIt) {
  NewJob labelled = job("k1", "ana", "r1");
  labelled.label = "fig. 2b <script>alert(1)</script> 'β = 30°'";
  const auto first = queue_->submit(labelled);
  EXPECT_EQ(first.job.label, labelled.label);
  NewJob twin = job("k1", "ben", "r2");
  twin.label = "ben's";
  const auto attached = queue_->submit(twin);
  ASSERT_EQ(attached.how, SubmitOutcome::How::kAttached);
  EXPECT_EQ(queue_->get(first.job.id)->label, labelled.label);
}

TEST_F(JobQueueTest, IdenticalWorkAttachesWhileRunningAndIsCachedWhenDone) {
  const auto first = queue_->submit(job("k1", "ana", "r1"));
  const auto twin = queue_->submit(job("k1", "ben", "r2"));
  EXPECT_EQ(twin.how, SubmitOutcome::How::kAttached);
  EXPECT_EQ(twin.job.id, first.job.id);
  const auto leased = queue_->lease_next("w1", "L1", 1000, 5000);
  ASSERT_TRUE(leased);
  v1::RunReport report;
  report.set_engine_version("0.1.0");
  report.mutable_discharge()->set_ended_by("measured");
  ASSERT_TRUE(queue_->finish("L1", v1::JOB_STATE_SUCCEEDED, &report, "measured"));
  const auto cached = queue_->submit(job("k1", "cleo", "r3"));
  EXPECT_EQ(cached.how, SubmitOutcome::How::kCached);
  EXPECT_EQ(cached.job.id, first.job.id);
  EXPECT_GT(cached.job.run_id, 0);
  const auto stored = store_->get(cached.job.run_id);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->summary().job_key(), "k1");  // stored under the job's key and owner
  EXPECT_EQ(stored->summary().owner(), "ana");
  auto fresh = job("k1", "cleo", "r4");
  fresh.skip_cache = true;
  EXPECT_EQ(queue_->submit(fresh).how, SubmitOutcome::How::kCreated);
}

// A load probe's repeated deduplicated submits (each with a new request id) grew the submissions
// table from 12 to 8818 rows. One row per owner and job, the owner's first: the request that
// created the job is always found again, and a later twin's retry finds the same job by its key.
TEST_F(JobQueueTest, RepeatedDeduplicatedSubmitsKeepOneRowPerOwnerAndJob) {
  const auto first = queue_->submit(job("k1", "ana", "r0"));
  for (int i = 1; i <= 50; ++i) {
    const auto again = queue_->submit(job("k1", i % 2 ? "ana" : "ben", "r" + std::to_string(i)));
    EXPECT_EQ(again.job.id, first.job.id);
  }
  Statement count(store_->database().handle(), "SELECT COUNT(*) FROM submissions");
  ASSERT_TRUE(count.step());
  EXPECT_EQ(count.integer(0), 2) << "one row for ana, one for ben";
  const auto retried = queue_->submit(job("k1", "ana", "r0"));  // the creating request
  EXPECT_EQ(retried.how, SubmitOutcome::How::kRetried);
  EXPECT_EQ(retried.job.id, first.job.id);
  EXPECT_EQ(queue_->submit(job("k1", "ana", "r7")).job.id, first.job.id);  // a twin's retry
  EXPECT_EQ(queue_->list({}).size(), 1u);
}

TEST_F(JobQueueTest, LeasesByPriorityThenFairlyAcrossOwners) {
  queue_->submit(job("a1", "ana"));
  queue_->submit(job("a2", "ana"));
  queue_->submit(job("b1", "ben"));
  queue_->submit(job("urgent", "cleo", "", 5));
  EXPECT_EQ(queue_->lease_next("w", "L1", 0, 1000)->job_key, "urgent");
  EXPECT_EQ(queue_->lease_next("w", "L2", 0, 1000)->job_key, "a1");
  // ana has a job in flight and ben none: ben's goes next although a2 is older.
  EXPECT_EQ(queue_->lease_next("w", "L3", 0, 1000)->job_key, "b1");
  EXPECT_EQ(queue_->lease_next("w", "L4", 0, 1000)->job_key, "a2");
  EXPECT_FALSE(queue_->lease_next("w", "L5", 0, 1000));
}

TEST_F(JobQueueTest, AnExpiredLeaseRequeuesUntilTheAttemptsRunOut) {
  const auto id = queue_->submit(job("k")).job.id;
  ASSERT_TRUE(queue_->lease_next("w1", "L1", 0, 1000));
  EXPECT_TRUE(queue_->renew("L1", 500, 1000));  // now expires at 1500
  EXPECT_TRUE(queue_->expire(1400, 2).empty());
  ASSERT_EQ(queue_->expire(1600, 2).size(), 1u);
  EXPECT_EQ(queue_->get(id)->state, v1::JOB_STATE_QUEUED);
  EXPECT_FALSE(queue_->renew("L1", 1700, 1000));  // the old lease is gone
  EXPECT_FALSE(queue_->finish("L1", v1::JOB_STATE_SUCCEEDED, nullptr, ""));
  ASSERT_TRUE(queue_->lease_next("w2", "L2", 2000, 1000));
  queue_->expire(5000, 2);
  const auto failed = queue_->get(id);
  EXPECT_EQ(failed->state, v1::JOB_STATE_FAILED);
  EXPECT_NE(failed->message.find("lost 2 times"), std::string::npos) << failed->message;
}

TEST_F(JobQueueTest, ACheckpointOutlivesALostLeaseAndGoesWhenTheJobEnds) {
  const auto j = queue_->submit(job("k1")).job;
  ASSERT_TRUE(queue_->lease_next("w1", "L1", 1000, 5000));
  // Binary bytes, zeros included, come back unchanged.
  const std::string state("\x00\x01\xff state", 9);
  EXPECT_TRUE(queue_->save_checkpoint("L1", {state, 1200, 0.0024}));
  EXPECT_FALSE(queue_->save_checkpoint("not-a-lease", {state, 1, 0.0}));
  EXPECT_EQ(queue_->get(j.id)->checkpoint_step, 1200);
  // The lease expires: the job is queued again with its checkpoint, for the next worker.
  queue_->expire(10000, 3);
  ASSERT_EQ(queue_->get(j.id)->state, v1::JOB_STATE_QUEUED);
  EXPECT_FALSE(queue_->save_checkpoint("L1", {state, 2400, 0.0048}))
      << "a lost lease saves nothing";
  const auto kept = queue_->checkpoint(j.id);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->state, state);
  EXPECT_EQ(kept->step, 1200);
  EXPECT_DOUBLE_EQ(kept->sim_time_s, 0.0024);
  ASSERT_TRUE(queue_->lease_next("w2", "L2", 11000, 5000));
  ASSERT_TRUE(queue_->finish("L2", v1::JOB_STATE_FAILED, nullptr, "numerical failure"));
  EXPECT_FALSE(queue_->checkpoint(j.id)) << "an ended job keeps no checkpoint";
  EXPECT_EQ(queue_->get(j.id)->checkpoint_step, 1200) << "but says how far it had come";
}

TEST_F(JobQueueTest, CancelTellsTheWorkerOnce) {
  const auto id = queue_->submit(job("k")).job.id;
  ASSERT_TRUE(queue_->lease_next("w1", "L1", 0, 1000));
  queue_->mark_running("L1");
  EXPECT_EQ(queue_->cancel(id)->state, v1::JOB_STATE_CANCELLED);
  const auto tell = queue_->cancelled_leases("w1");
  ASSERT_EQ(tell.size(), 1u);
  EXPECT_EQ(tell[0].lease_id, "L1");
  queue_->clear_lease(id);
  EXPECT_TRUE(queue_->cancelled_leases("w1").empty());
  EXPECT_FALSE(
      queue_->finish("L1", v1::JOB_STATE_SUCCEEDED, nullptr, ""));  // a late result is not taken
  EXPECT_EQ(queue_->get(id)->state, v1::JOB_STATE_CANCELLED);
}

TEST_F(JobQueueTest, SurvivesReopening) {
  const auto id = queue_->submit(job("k", "ana", "r")).job.id;
  queue_.reset();
  store_.reset();
  RunStore store(path_);
  JobQueue again(store);
  EXPECT_EQ(again.get(id)->state, v1::JOB_STATE_QUEUED);
  EXPECT_EQ(again.submit(job("k", "ana", "r")).how, SubmitOutcome::How::kRetried);
}

}  // namespace
}  // namespace siloflow::storage

namespace siloflow::storage {
namespace {

// The life cycle of storage/job_state.h: its terminal set, its steps, and the names the jobs
// table keeps, each state and back.
TEST(JobStates, TerminalSetTransitionsAndNames) {
  for (auto s : {v1::JOB_STATE_SUCCEEDED, v1::JOB_STATE_CLOGGED, v1::JOB_STATE_FAILED,
                 v1::JOB_STATE_CANCELLED}) {
    EXPECT_TRUE(is_terminal(s)) << job_state_name(s);
    EXPECT_FALSE(can_transition(s, v1::JOB_STATE_QUEUED)) << "a terminal state never changes";
    EXPECT_FALSE(can_transition(s, v1::JOB_STATE_CANCELLED));
  }
  for (auto s : {v1::JOB_STATE_QUEUED, v1::JOB_STATE_LEASED, v1::JOB_STATE_RUNNING}) {
    EXPECT_FALSE(is_terminal(s));
    EXPECT_TRUE(can_transition(s, v1::JOB_STATE_CANCELLED)) << "a user may cancel it";
  }
  EXPECT_TRUE(can_transition(v1::JOB_STATE_QUEUED, v1::JOB_STATE_LEASED));
  EXPECT_FALSE(can_transition(v1::JOB_STATE_QUEUED, v1::JOB_STATE_SUCCEEDED));
  EXPECT_TRUE(can_transition(v1::JOB_STATE_RUNNING, v1::JOB_STATE_QUEUED));  // a lost lease
  EXPECT_FALSE(can_transition(v1::JOB_STATE_RUNNING, v1::JOB_STATE_LEASED));
  EXPECT_EQ(sql_list(kActiveStates), "('leased', 'running')");
  for (int i = v1::JobState_MIN; i <= v1::JobState_MAX; ++i) {
    const auto s = static_cast<v1::JobState>(i);
    if (s == v1::JOB_STATE_UNSPECIFIED) continue;
    EXPECT_EQ(job_state_from_name(job_state_name(s)), s) << i;
  }
  EXPECT_EQ(job_state_from_name("done"), v1::JOB_STATE_UNSPECIFIED);
  EXPECT_EQ(job_state_of_run("clogged"), v1::JOB_STATE_CLOGGED);
  EXPECT_EQ(job_state_of_run("emptied"), v1::JOB_STATE_SUCCEEDED);
}

// A job ends only in a terminal state; anything else is a programming error, refused.
TEST(JobStates, FinishRefusesAStateThatIsNotTerminal) {
  const std::string path = siloflow::testing::temp_store_path("siloflow_states_");
  {
    RunStore store(path);
    JobQueue queue(store);
    NewJob job;
    job.job_key = "k", job.owner = "ana", job.spec = "x";
    queue.submit(job);
    ASSERT_TRUE(queue.lease_next("w", "L", 0, 1000));
    EXPECT_THROW(queue.finish("L", v1::JOB_STATE_RUNNING, nullptr, ""), StoreError);
    EXPECT_EQ(queue.by_lease("L")->state, v1::JOB_STATE_LEASED);
  }
  siloflow::testing::remove_store_files(path);
}

}  // namespace
}  // namespace siloflow::storage
