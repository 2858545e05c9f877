// A fixed team of threads that run one body together and meet at barriers. The caller is thread 0.
// Each thread owns a range of beads in a step, so a result never depends on scheduling.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

namespace siloflow::dem {

// A cheap clock for comparing how long the threads were busy: the time-stamp counter where there is
// one (a steady_clock read took some 4 µs on the 2 vCPU KVM machine, three a step cost 3–4 % of a
// standard-bed step on one thread), steady_clock's ticks elsewhere. Only ratios mean anything.
inline std::uint64_t tick_count() {
#if defined(__x86_64__) || defined(__i386__)
  return __rdtsc();
#else
  return static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

// A count that one thread raises and others wait for: "my part of sweep k is done", where the
// raising thread has no reason to wait for anyone, as a barrier would make it. Release on raise,
// acquire on wait: what the raiser wrote before is visible to the waiter after.
class alignas(64) TeamSignal {
 public:
  void raise(std::uint64_t count) { value_.store(count, std::memory_order_release); }
  // Returns once the count is at least `count`: spins, then yields, as ThreadTeam::barrier does.
  void wait_for(std::uint64_t count) const;

 private:
  std::atomic<std::uint64_t> value_{0};
};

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
  void barrier() {
    barrier([] {});
  }
  // As barrier(), and the last thread to arrive calls last() before any thread leaves: last() may
  // read what every thread wrote before arriving, and every thread reads what it wrote after.
  template <typename Last>
  void barrier(Last&& last) {
    if (size_ == 1) {
      last();
      return;
    }
    const unsigned gen = barrier_generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == size_) {
      last();
      arrived_.store(0, std::memory_order_relaxed);
      barrier_generation_.fetch_add(1, std::memory_order_acq_rel);
      return;
    }
    wait_for_generation_after(gen);
  }

  // The half-open range [begin, end) of n items that thread t owns in an even split.
  static std::size_t begin(std::size_t n, int t, int threads) {
    return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
  }

 private:
  void worker_loop(int index);
  void wait_for_generation_after(unsigned gen) const;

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
