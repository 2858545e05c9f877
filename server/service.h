// siloflowd's two gRPC services on the callback API: the client API (Submit, SubmitSweep, Watch,
// Get, List, Cancel, QueryRuns, GetRun, Fit) and the worker API (Synchronize, Upload). Reactors
// only parse, authorise and hand over; the store and the scheduler live on the Executor's thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <grpcpp/health_check_service_interface.h>

#include "server/auth.h"
#include "server/executor.h"
#include "server/read_pool.h"
#include "siloflow/v1/siloflow.grpc.pb.h"
#include "storage/job_queue.h"

namespace siloflow::server {

// Milliseconds since the epoch, from the system clock: the scheduler's clock unless a test gives
// its own.
std::int64_t system_clock_ms();

struct ServiceConfig {
  std::int64_t sync_interval_ms = 500;  // a worker's next Synchronize is due within this
  std::int64_t lease_grace_ms = 2000;   // missed by more than this: the lease expires
  std::int64_t long_poll_ms = 2000;     // an idle worker's Synchronize waits this for work
  int max_attempts = 3;                 // leases before a job fails
  int max_queued_per_owner = 1000;
  // After a restart, and after the store could not be written for a while, the leases that were
  // out get this long to be renewed by their workers (whose back-off reaches 10 s) before they
  // expire; one that expires all the same does not count as a lost attempt.
  std::int64_t restart_grace_ms = 30000;
  // Threads (each with its own read-only connection) that answer QueryRuns, GetRun and Fit
  // beside the store's one writing thread.
  int read_threads = 2;
  // The most work one job may ask for: beads × steps (settling and discharge at their time
  // limits). Twice a default paper-scale run (1.2e5 beads, 31 s at t_c/50: 1.9e12).
  double max_bead_steps = 4e12;
  // The clock of leases and long polls: expiry, requeueing and poll deadlines read only this, so
  // a fault test drives them with a fake clock instead of waiting.
  std::function<std::int64_t()> clock_ms = system_clock_ms;
};

class WatchReactor;
class SyncPoll;

// What a unary call's work on the store's thread gives back: the status to finish the call with,
// or nullopt when the work keeps the call to finish it later (a worker's long poll).
using CallAnswer = std::optional<grpc::Status>;

// The scheduler behind the reactors: the store, the queue, the leases, the watchers and the
// workers' long polls. Everything here runs on the executor's thread (reactors post to it and
// finish from it); time comes only from config.clock_ms, so the lease rules of the job life cycle
// (storage/job_state.h) can be driven by a test's clock.
class SiloflowState {
 public:
  SiloflowState(const std::string& db_path, TokenTable tokens, ServiceConfig config);
  ~SiloflowState();

  const TokenTable& tokens() const { return tokens_; }
  const ServiceConfig& config() const { return config_; }
  Executor& executor() { return *executor_; }

  // Runs `work` on the store's thread and finishes the call with what it returns. A store failure
  // (a full disk, a read-only or vanished file) is an answer too: UNAVAILABLE with SQLite's
  // reason, so no caller waits for its deadline; the store is then marked unwritable until a
  // probe write succeeds again.
  void answer(grpc::ServerUnaryReactor* reactor, std::function<CallAnswer()> work);
  // Runs `work` on a thread of the read pool with its read-only store, and finishes the call
  // with what it returns; a failure is answered as answer() does, without marking the store.
  void answer_read(grpc::ServerUnaryReactor* reactor,
                   std::function<grpc::Status(storage::RunStore& reader)> work);
  // The status a store failure is answered with; marks the store unwritable when SQLite failed.
  grpc::Status store_failure(const std::exception& e);
  // Reported by GetServerStatus and the gRPC health service ("siloflow.store"): set from the
  // server's main thread once the health service exists.
  void set_health_service(grpc::HealthCheckServiceInterface* health);

  // Runs `task` on a thread of the read pool, with its read-only store.
  void read(ReadPool::Task task);
  // Every event published from now on, on the store's thread (where it must not block): the web
  // view's live stream. Set once.
  void set_event_listener(std::function<void(const v1::JobEvent&)> listener);
  static v1::Job to_proto(const storage::JobRow& row);

  // Executor thread only.
  storage::RunStore& store() { return store_; }
  storage::JobQueue& queue() { return queue_; }
  void publish_state(const storage::JobRow& row);
  void publish(std::int64_t job_id, v1::JobEvent event);
  void watch(std::int64_t job_id, WatchReactor* w);
  void unwatch(std::int64_t job_id, WatchReactor* w);
  void add_poll(SyncPoll* poll);
  void serve_polls(bool timeouts_only_after_deadline);
  // Leases the next queued job to the worker into `response`; the caller publishes its state
  // once the lease is committed.
  std::optional<storage::JobRow> lease_for(const std::string& worker_id,
                                           v1::SyncResponse* response);
  std::int64_t now_ms() const;
  void tick();
  // Empty while the store can be written; else why not (SQLite's reason).
  const std::string& store_problem() const { return store_problem_; }
  // What GetServerStatus answers.
  v1::ServerStatus server_status();
  // A worker renewed this lease: it no longer needs the grace.
  void lease_renewed(const std::string& lease_id) { graced_leases_.erase(lease_id); }

 private:
  // Every lease out gets config_.restart_grace_ms from now; `why` is logged.
  void grant_lease_grace(const std::string& why);
  // One probe write; on success after a failure the store is writable again.
  void check_store_writable();
  void set_store_problem(const std::string& problem);
  TokenTable tokens_;
  ServiceConfig config_;
  storage::RunStore store_;
  storage::JobQueue queue_;
  std::map<std::int64_t, std::set<WatchReactor*>> watchers_;
  std::map<std::int64_t, std::int64_t> sequence_;
  std::vector<SyncPoll*> polls_;
  std::set<std::string> graced_leases_;  // leases in their grace, not yet renewed
  std::int64_t grace_ends_ms_ = 0;       // after this, graced_leases_ is emptied
  std::string store_problem_;
  std::int64_t next_store_probe_ms_ = 0;
  std::int64_t store_down_since_ms_ = 0;
  grpc::HealthCheckServiceInterface* health_ = nullptr;
  std::function<void(const v1::JobEvent&)> event_listener_;
  ReadPool reads_;
  std::unique_ptr<Executor> executor_;  // last: stops first
};

class ClientService final : public v1::Siloflow::CallbackService {
 public:
  explicit ClientService(SiloflowState& state) : s_(state) {}
  grpc::ServerUnaryReactor* Submit(grpc::CallbackServerContext*, const v1::SubmitRequest*,
                                   v1::Job*) override;
  grpc::ServerUnaryReactor* SubmitSweep(grpc::CallbackServerContext*, const v1::SweepRequest*,
                                        v1::Sweep*) override;
  grpc::ServerWriteReactor<v1::JobEvent>* Watch(grpc::CallbackServerContext*,
                                                const v1::JobRef*) override;
  grpc::ServerUnaryReactor* Get(grpc::CallbackServerContext*, const v1::JobRef*, v1::Job*) override;
  grpc::ServerUnaryReactor* List(grpc::CallbackServerContext*, const v1::ListJobsRequest*,
                                 v1::ListJobsResponse*) override;
  grpc::ServerUnaryReactor* Cancel(grpc::CallbackServerContext*, const v1::JobRef*,
                                   v1::Job*) override;
  grpc::ServerUnaryReactor* QueryRuns(grpc::CallbackServerContext*, const v1::QueryRunsRequest*,
                                      v1::QueryRunsResponse*) override;
  grpc::ServerUnaryReactor* GetRun(grpc::CallbackServerContext*, const v1::RunRef*,
                                   v1::RunResult*) override;
  grpc::ServerUnaryReactor* Fit(grpc::CallbackServerContext*, const v1::FitRequest*,
                                v1::FitResponse*) override;
  grpc::ServerUnaryReactor* GetServerStatus(grpc::CallbackServerContext*,
                                            const v1::ServerStatusRequest*,
                                            v1::ServerStatus*) override;

 private:
  // On the store's thread: the job's current state (and its result, if it has ended) to `w`.
  void start_watch(std::int64_t job_id, WatchReactor* w);
  SiloflowState& s_;
};

class WorkerService final : public v1::SiloflowWorker::CallbackService {
 public:
  explicit WorkerService(SiloflowState& state) : s_(state) {}
  grpc::ServerUnaryReactor* Synchronize(grpc::CallbackServerContext*, const v1::SyncRequest*,
                                        v1::SyncResponse*) override;
  grpc::ServerReadReactor<v1::ResultChunk>* Upload(grpc::CallbackServerContext*,
                                                   v1::UploadResponse*) override;

 private:
  SiloflowState& s_;
};

}  // namespace siloflow::server
