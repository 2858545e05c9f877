// The server's read pool (server/read_pool.h) beside the store's one writer, as the server runs
// them: reads on the pool's threads while runs are committed, every task run once, and what is
// queued at destruction still answered. Built into the ThreadSanitizer tree too (thread_tests).
#include "server/read_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "tests/unit/temp_store.h"
#include "wire/job_key.h"

namespace siloflow::server {
namespace {

class ReadPoolTest : public ::testing::Test {
 protected:
  void SetUp() override { path_ = testing::temp_store_path("siloflow_read_pool_"); }
  void TearDown() override { testing::remove_store_files(path_); }
  static v1::RunReport report(double radius_cm) {
    v1::RunReport r;
    r.set_engine_version("0.1.0");
    r.mutable_parameters()->set_orifice_radius_cm(radius_cm);
    r.mutable_parameters()->set_width_cm(10);
    r.mutable_discharge()->set_ended_by("measured");
    return r;
  }
  std::string path_;
};

// 20 runs committed one by one while the pool's two threads answer 60 reads: each read counts 0 to
// 20 runs, never fewer than its thread counted before; every row it lists has its whole report
// (a run is never seen half written); every task runs once; the reads posted after the last
// commit see all 20.
TEST_F(ReadPoolTest, ReadsBesideTheWriterSeeWholeCommitsAndEveryTaskRunsOnce) {
  constexpr int kRuns = 20, kReads = 60;
  storage::RunStore writer(path_);  // opens and migrates the store before any reader
  std::atomic<int> answered{0};
  std::mutex seen_mutex;
  std::vector<std::int64_t> seen;
  std::map<std::thread::id, std::int64_t> last_seen;  // by the pool's thread
  {
    ReadPool pool(path_, 2);
    std::thread writing([&] {
      for (int k = 0; k < kRuns; ++k) {
        writer.insert(report(0.5 + 0.01 * k), wire::fingerprint(std::to_string(k)), "ana");
      }
    });
    for (int k = 0; k < kReads; ++k) {
      pool.post([&](ReadPool::Connection& connection) {
        const std::int64_t count = connection.store().run_count();
        const auto rows = connection.store().query_all({});
        EXPECT_GE(static_cast<std::int64_t>(rows.size()), count);  // read later, never fewer
        for (const auto& row : rows) {
          const auto run = connection.store().get(row.run_id());
          ASSERT_TRUE(run.has_value()) << "run " << row.run_id() << " listed without its report";
          EXPECT_EQ(run->summary().orifice_radius_cm(), row.orifice_radius_cm());
        }
        std::lock_guard lock(seen_mutex);
        seen.push_back(count);
        std::int64_t& last = last_seen[std::this_thread::get_id()];
        EXPECT_GE(count, last);
        last = count;
        ++answered;
      });
    }
    writing.join();
    for (int k = 0; k < kReads; ++k) {
      pool.post([&](ReadPool::Connection& connection) {
        EXPECT_EQ(connection.store().run_count(), kRuns);
        ++answered;
      });
    }
  }  // the destructor answers what is still queued, then joins
  EXPECT_EQ(answered.load(), 2 * kReads);
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(kReads));
  for (const std::int64_t count : seen) {
    EXPECT_GE(count, 0);
    EXPECT_LE(count, kRuns);
  }
}

// A task that throws is logged and the thread goes on answering the next.
TEST_F(ReadPoolTest, ATaskThatThrowsDoesNotStopItsThread) {
  storage::RunStore writer(path_);
  std::atomic<int> answered{0};
  {
    ReadPool pool(path_, 1);
    pool.post([](ReadPool::Connection&) { throw std::runtime_error("a read that failed"); });
    pool.post([&](ReadPool::Connection& connection) {
      EXPECT_EQ(connection.store().run_count(), 0);
      ++answered;
    });
  }
  EXPECT_EQ(answered.load(), 1);
}

}  // namespace
}  // namespace siloflow::server
