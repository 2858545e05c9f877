// Threads that answer reads of the run store (QueryRuns, GetRun, Fit) on their own read-only
// SQLite connections, beside the one store thread that writes (server/executor.h).
//
// Why: with every call's SQL on the store thread, 64 clients of QueryRuns (4 ms for a page of
// 100 over 10^5 runs) queued Submits behind them; p99 of both was ~130 ms (tests/RELIABILITY.md).
// The store is in WAL mode, so a reader sees the last commit and never blocks the writer or is
// blocked by it.
//
// Contract: a task runs on one of the pool's threads with that thread's own Connection, in no
// order across tasks. Connection::store() opens the thread's read-only store on first use (after
// the writer has opened and migrated it) and throws StoreError while it cannot be opened, so a
// task catches that and answers its caller like any other store failure. A task that throws
// anyway is logged. The destructor runs what is queued, then joins.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "storage/run_store.h"

namespace siloflow::server {

class ReadPool {
 public:
  class Connection {
   public:
    explicit Connection(const std::string& db_path) : db_path_(db_path) {}
    storage::RunStore& store();

   private:
    const std::string& db_path_;
    std::unique_ptr<storage::RunStore> store_;
  };
  using Task = std::function<void(Connection& connection)>;
  ReadPool(std::string db_path, int threads);
  ~ReadPool();
  ReadPool(const ReadPool&) = delete;
  ReadPool& operator=(const ReadPool&) = delete;
  void post(Task task);

 private:
  void loop();
  std::string db_path_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace siloflow::server
