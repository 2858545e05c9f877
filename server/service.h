// siloflowd's two gRPC services on the callback API: the client API (Submit, SubmitSweep, Watch,
// Get, List, Cancel, QueryRuns, GetRun, Fit) and the worker API (Synchronize, Upload). Reactors
// only parse, authorise and hand over; the store and the scheduler live on the Executor's thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "server/auth.h"
#include "server/executor.h"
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
  // The most work one job may ask for: beads × steps (settling and discharge at their time
  // limits). Twice a default paper-scale run (1.2e5 beads, 31 s at t_c/50: 1.9e12).
  double max_bead_steps = 4e12;
  // The clock of leases and long polls: expiry, requeueing and poll deadlines read only this, so
  // a fault test drives them with a fake clock instead of waiting.
  std::function<std::int64_t()> clock_ms = system_clock_ms;
};

class WatchReactor;
class SyncPoll;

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

  // Executor thread only.
  storage::RunStore& store() { return store_; }
  storage::JobQueue& queue() { return queue_; }
  v1::Job to_proto(const storage::JobRow& row);
  void publish_state(const storage::JobRow& row);
  void publish(std::int64_t job_id, v1::JobEvent event);
  void watch(std::int64_t job_id, WatchReactor* w);
  void unwatch(std::int64_t job_id, WatchReactor* w);
  void add_poll(SyncPoll* poll);
  void serve_polls(bool timeouts_only_after_deadline);
  bool lease_for(const std::string& worker_id, v1::SyncResponse* response);
  std::int64_t now_ms() const;
  void tick();

 private:
  TokenTable tokens_;
  ServiceConfig config_;
  storage::RunStore store_;
  storage::JobQueue queue_;
  std::map<std::int64_t, std::set<WatchReactor*>> watchers_;
  std::map<std::int64_t, std::int64_t> sequence_;
  std::vector<SyncPoll*> polls_;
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

 private:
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
