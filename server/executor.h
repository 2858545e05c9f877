// One thread that owns the store: every SQL statement and every state change runs here, in order,
// never inside a gRPC reactor callback. Reactors post closures and finish from this thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

namespace siloflow::server {

class Executor {
 public:
  // `tick` runs on the thread every `period` (lease expiry, long-poll timeouts).
  Executor(std::function<void()> tick, std::chrono::milliseconds period);
  ~Executor();  // runs what is queued, then stops
  void post(std::function<void()> task);

 private:
  void loop();
  std::function<void()> tick_;
  std::chrono::milliseconds period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace siloflow::server
