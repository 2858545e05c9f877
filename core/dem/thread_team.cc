#include "core/dem/thread_team.h"

#include <stdexcept>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SILOFLOW_PAUSE() _mm_pause()
#else
#define SILOFLOW_PAUSE() ((void)0)
#endif

namespace siloflow::dem {
namespace {

// A settled packing's velocities decay towards zero without bound and reach subnormal numbers,
// where every operation costs ~100 cycles. Flushing them to zero changes nothing physical, and
// every thread of the team does it, so results stay independent of the thread count.
class FlushSubnormals {
 public:
#if defined(__SSE__)
  FlushSubnormals() : saved_(_mm_getcsr()) {
    _mm_setcsr(saved_ | 0x8040u);
  }  // FTZ | DAZ
  ~FlushSubnormals() {
    _mm_setcsr(saved_);
  }

 private:
  unsigned saved_;
#endif
};

// Spin briefly (a step's phases are tens of microseconds), then give the core away if it is
// contended.
template <typename Done>
void wait_until(Done done) {
  for (int spins = 0; !done();) {
    if (++spins < 4096) {
      SILOFLOW_PAUSE();
    } else {
      std::this_thread::yield();
    }
  }
}

}  // namespace

void TeamSignal::wait_for(std::uint64_t count) const {
  wait_until([&] { return value_.load(std::memory_order_acquire) >= count; });
}

ThreadTeam::ThreadTeam(int threads) : size_(threads) {
  if (threads < 1) throw std::invalid_argument("thread count must be at least 1");
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadTeam::worker_loop(int index) {
  std::size_t seen = 0;
  for (;;) {
    const std::function<void(int)>* body;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      body = body_;
    }
    try {
      FlushSubnormals flush;
      (*body)(index);
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    std::lock_guard lock(mutex_);
    if (--running_ == 0) done_.notify_one();
  }
}

void ThreadTeam::run(const std::function<void(int)>& body) {
  {
    std::lock_guard lock(mutex_);
    body_ = &body;
    running_ = size_ - 1;
    ++generation_;
    error_ = nullptr;
  }
  wake_.notify_all();
  std::exception_ptr own;
  try {
    FlushSubnormals flush;
    body(0);
  } catch (...) {
    own = std::current_exception();
  }
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return running_ == 0; });
  if (own) std::rethrow_exception(own);
  if (error_) std::rethrow_exception(error_);
}

void ThreadTeam::wait_for_generation_after(unsigned gen) const {
  wait_until([&] { return barrier_generation_.load(std::memory_order_acquire) != gen; });
}

}  // namespace siloflow::dem
