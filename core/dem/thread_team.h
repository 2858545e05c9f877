// A fixed team of threads that run one body together and meet at barriers. The caller is thread 0.
// Each thread owns a fixed range of beads, so a result never depends on scheduling.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace siloflow::dem {

class ThreadTeam {
 public:
  explicit ThreadTeam(int threads);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return size_; }

  // Runs body(thread_index) on every thread and returns when all have finished.
  void run(const std::function<void(int)>& body);

  // Called by every thread of a running body; returns when all have arrived.
  void barrier();

  // The half-open range [begin, end) of n items that thread t owns.
  static std::size_t begin(std::size_t n, int t, int threads) {
    return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
  }

 private:
  void worker_loop(int index);

  int size_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* body_ = nullptr;
  std::size_t generation_ = 0;
  int running_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;

  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> barrier_generation_{0};
};

}  // namespace siloflow::dem
