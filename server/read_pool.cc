#include "server/read_pool.h"

#include <spdlog/spdlog.h>

namespace siloflow::server {

storage::RunStore& ReadPool::Connection::store() {
  if (!store_) store_ = std::make_unique<storage::RunStore>(db_path_, storage::Access::read_only);
  return *store_;
}

ReadPool::ReadPool(std::string db_path, int threads) : db_path_(std::move(db_path)) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { loop(); });
}

ReadPool::~ReadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

void ReadPool::post(Task task) {
  {
    std::lock_guard lock(mutex_);
    tasks_.push_back(std::move(task));
  }
  wake_.notify_one();
}

void ReadPool::loop() {
  Connection connection(db_path_);
  for (;;) {
    Task task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !tasks_.empty(); });
      if (tasks_.empty()) return;  // stopping, and nothing left to answer
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    try {
      task(connection);
    } catch (const std::exception& e) {
      spdlog::error("store read failed: {}", e.what());
    }
  }
}

}  // namespace siloflow::server
