// The web view's live feed: every job event the server publishes, as JSON, numbered, kept in a
// ring of the last `capacity`, and each job's last progress and blocks while it runs.
//
// Contract: publish() is called on the store's thread and only takes a mutex (it never waits on a
// browser); each Server-Sent Events stream calls wait() from its own HTTP thread with the number
// of the last event it sent, and gets the events after it. A stream that fell further behind
// than the ring holds is told so (`missed`) and the page reloads its lists instead of showing a
// hole. close() wakes every stream to end.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::server {

class EventHub {
 public:
  explicit EventHub(std::size_t capacity = 2048) : capacity_(capacity) {}

  // Store thread. A result event is sent as the run's row (its report is fetched by the page
  // that shows it); progress and blocks are also kept per job until the job ends.
  void publish(const v1::JobEvent& event);

  struct Batch {
    std::vector<std::pair<std::uint64_t, std::string>> events;  // number, JSON
    bool missed = false;  // events after `after` were dropped from the ring, or `after` is
                          // a number of an earlier server's (a browser back after a restart)
    bool closed = false;
    std::uint64_t last = 0;  // where the stream is now: its next wait's `after`
  };
  // Waits up to `timeout` for events numbered after `after`.
  Batch wait(std::uint64_t after, std::chrono::milliseconds timeout);
  std::uint64_t last_number();
  void close();

  // What a page loaded mid-run needs: the job's last progress and its blocks so far, as JSON
  // (null when the job is not running).
  nlohmann::ordered_json live(std::int64_t job_id);
  std::map<std::int64_t, nlohmann::ordered_json> live_progress();

 private:
  struct Live {
    nlohmann::ordered_json progress;
    nlohmann::ordered_json blocks = nlohmann::ordered_json::array();
  };
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::string> ring_;
  std::uint64_t last_ = 0;  // the number of ring_.back()
  bool closed_ = false;
  std::map<std::int64_t, Live> live_;
};

}  // namespace siloflow::server
