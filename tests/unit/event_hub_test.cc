// The web view's live feed (server/event_hub.h): a stream gets every event after the one it last
// sent, in order; one that fell behind the ring is told so rather than shown a hole; a job's
// progress and blocks are kept while it runs and dropped when it ends; close() ends every wait.
#include "server/event_hub.h"

#include <gtest/gtest.h>

#include <thread>

namespace siloflow::server {
namespace {

v1::JobEvent block(int job, int index) {
  v1::JobEvent e;
  e.set_job_id(std::to_string(job));
  e.mutable_block()->set_index(index);
  e.mutable_block()->set_rate_beads_per_s(1000 + index);
  return e;
}

v1::JobEvent state(int job, v1::JobState s) {
  v1::JobEvent e;
  e.set_job_id(std::to_string(job));
  e.mutable_state()->set_job_id(std::to_string(job));
  e.mutable_state()->set_state(s);
  return e;
}

TEST(EventHub, AStreamGetsEveryEventAfterItsLastInOrder) {
  EventHub hub(8);
  for (int i = 0; i < 3; ++i) hub.publish(block(1, i));
  const auto batch = hub.wait(1, std::chrono::milliseconds(0));
  ASSERT_EQ(batch.events.size(), 2u);
  EXPECT_EQ(batch.events[0].first, 2u);
  EXPECT_EQ(batch.events[1].first, 3u);
  EXPECT_NE(batch.events[1].second.find("\"index\":2"), std::string::npos)
      << batch.events[1].second;
  EXPECT_FALSE(batch.missed);
  EXPECT_TRUE(hub.wait(3, std::chrono::milliseconds(0)).events.empty());
}

TEST(EventHub, AStreamBehindTheRingIsToldItMissedEvents) {
  EventHub hub(4);
  for (int i = 0; i < 10; ++i) hub.publish(block(1, i));
  const auto batch = hub.wait(2, std::chrono::milliseconds(0));
  EXPECT_TRUE(batch.missed);
  ASSERT_EQ(batch.events.size(), 4u);  // what the ring still holds: 7..10
  EXPECT_EQ(batch.events.front().first, 7u);
}

// A browser that reconnects to a restarted server names an event of the old one.
TEST(EventHub, ANumberFromAnEarlierServerIsToldItMissedEvents) {
  EventHub hub;
  hub.publish(block(1, 0));
  const auto batch = hub.wait(500, std::chrono::seconds(30));  // at once, not after 30 s
  EXPECT_TRUE(batch.missed);
  EXPECT_EQ(batch.last, 1u);
  hub.publish(block(1, 1));
  EXPECT_EQ(hub.wait(batch.last, std::chrono::milliseconds(0)).events.size(), 1u);
}

TEST(EventHub, KeepsARunningJobsBlocksUntilItEnds) {
  EventHub hub;
  hub.publish(state(5, v1::JOB_STATE_RUNNING));
  hub.publish(block(5, 0));
  hub.publish(block(5, 1));
  ASSERT_FALSE(hub.live(5).is_null());
  EXPECT_EQ(hub.live(5)["blocks"].size(), 2u);
  hub.publish(state(5, v1::JOB_STATE_SUCCEEDED));
  EXPECT_TRUE(hub.live(5).is_null());
}

TEST(EventHub, CloseEndsAWaitingStream) {
  EventHub hub;
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    hub.close();
  });
  const auto start = std::chrono::steady_clock::now();
  const auto batch = hub.wait(0, std::chrono::seconds(30));
  closer.join();
  EXPECT_TRUE(batch.closed);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

}  // namespace
}  // namespace siloflow::server
