#include "server/executor.h"

#include <spdlog/spdlog.h>

namespace siloflow::server {

Executor::Executor(std::function<void()> tick, std::chrono::milliseconds period)
    : tick_(std::move(tick)), period_(period), thread_([this] { loop(); }) {}

Executor::~Executor() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void Executor::post(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    tasks_.push_back(std::move(task));
  }
  wake_.notify_one();
}

void Executor::loop() {
  auto next_tick = std::chrono::steady_clock::now() + period_;
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, next_tick, [&] { return stopping_ || !tasks_.empty(); });
      if (tasks_.empty() && stopping_) return;
      if (!tasks_.empty()) {
        task = std::move(tasks_.front());
        tasks_.pop_front();
      }
    }
    // A failing task must not take the server down: it has answered its caller already or will
    // be answered by its own error path; log and go on.
    try {
      if (task) task();
      if (std::chrono::steady_clock::now() >= next_tick) {
        next_tick = std::chrono::steady_clock::now() + period_;
        if (tick_) tick_();
      }
    } catch (const std::exception& e) {
      spdlog::error("store task failed: {}", e.what());
    }
  }
}

}  // namespace siloflow::server
