// siloflow-worker: leases jobs from siloflowd, runs the engine, streams progress and each flow-rate
// block as it happens, checkpoints the run every --checkpoint-interval, and uploads the report.
// Runs --slots jobs at once, each with --threads. A job leased with a checkpoint resumes from it.
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "core/dem/simulation.h"
#include "core/dem/state_codec.h"
#include "core/protocol/discharge.h"
#include "siloflow/v1/siloflow.grpc.pb.h"
#include "wire/channel_credentials.h"
#include "wire/run_report.h"
#include "wire/spec_convert.h"

namespace {

using namespace siloflow;
std::atomic<bool> g_stopping{false};

struct Connection {
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::SiloflowWorker::Stub> stub;
  std::string token;
  double checkpoint_interval_s = 60.0;  // wall-clock; 0: never
  std::string worker_id;
  void authorize(grpc::ClientContext& ctx) const {
    ctx.AddMetadata("authorization", "Bearer " + token);
  }
};

// One leased job on its own thread; the observer streams to the server as the run goes.
class JobRunner : public protocol::DischargeObserver {
 public:
  JobRunner(const Connection& c, v1::Execute ex, int threads)
      : conn_(c), ex_(std::move(ex)), threads_(threads) {
    thread_ = std::thread([this] { run(); });
  }
  // A worker that stops lets its runs see g_stopping (checkpoint, give the lease back); anything
  // else that ends a runner early cancels it.
  ~JobRunner() {
    if (!g_stopping) cancel();
    thread_.join();
  }
  void cancel() { cancelled_ = true; }
  bool done() const { return done_; }
  const v1::Lease& lease() const { return ex_.lease(); }
  v1::Progress progress() {
    std::lock_guard lock(mutex_);
    return last_progress_;
  }

  void on_progress(const protocol::Progress& p) override {
    v1::Progress out;
    out.set_phase(p.phase == protocol::Phase::kSettling ? "settling" : "discharging");
    out.set_phase_time_s(p.phase_time_s);
    out.set_phase_time_limit_s(p.phase_time_limit_s);
    out.set_beads_above_exit(p.beads_above_exit);
    out.set_blocks_measured(p.blocks_measured);
    out.set_blocks_wanted(p.blocks_wanted);
    out.set_current_rate_beads_per_s(p.current_rate_beads_per_s);
    {
      std::lock_guard lock(mutex_);
      last_progress_ = out;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_sent_ < std::chrono::milliseconds(250)) return;
    last_sent_ = now;
    v1::ResultChunk c;
    *c.mutable_progress() = out;
    send(c);
  }
  void on_block(const measure::FlowRateBlock& b) override {
    v1::ResultChunk c;
    *c.mutable_block() = wire::to_flow_rate_block(b);
    send(c);
  }
  void on_profiles(const measure::ExitProfiles& p) override {
    // A snapshot supersedes the last: one every two seconds is enough for a live plot.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_profile_ < std::chrono::seconds(2)) return;
    last_profile_ = now;
    v1::ResultChunk c;
    *c.mutable_profile() = wire::to_exit_profiles(p);
    send(c);
  }
  bool cancel_requested() override { return cancelled_ || g_stopping; }
  bool checkpoint_due() override {
    if (stopping()) return true;  // the last checkpoint before the lease goes back
    if (conn_.checkpoint_interval_s <= 0.0) return false;
    return std::chrono::steady_clock::now() - last_checkpoint_ >=
           std::chrono::duration<double>(conn_.checkpoint_interval_s);
  }
  void on_checkpoint(protocol::Checkpoint c) override {
    last_checkpoint_ = std::chrono::steady_clock::now();
    v1::ResultChunk chunk;
    auto* out = chunk.mutable_checkpoint();
    out->set_state(std::move(c.state));
    out->set_step(c.step);
    out->set_sim_time_s(c.sim_time_s);
    out->set_phase(c.phase == protocol::Phase::kSettling ? "settling" : "discharging");
    send(std::move(chunk));
  }

 private:
  void open_stream() {
    context_ = std::make_unique<grpc::ClientContext>();
    conn_.authorize(*context_);
    writer_ = conn_.stub->Upload(context_.get(), &response_);
  }
  grpc::Status close_stream() {
    if (!writer_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no stream");
    writer_->WritesDone();
    const auto status = writer_->Finish();
    writer_.reset();
    return status;
  }
  // Live chunks are best effort: a broken stream is reopened once per chunk, and a chunk lost to
  // a down server is only a display's loss. The report is retried until it lands (finish()).
  void send(v1::ResultChunk c) {
    *c.mutable_lease() = ex_.lease();
    if (!writer_) open_stream();
    if (!writer_->Write(c)) {
      close_stream();
      open_stream();
      writer_->Write(c);
    }
  }
  void finish(v1::ResultChunk c) {
    *c.mutable_lease() = ex_.lease();
    // A stream of its own: the live stream's answer may carry a refusal of an earlier chunk (a
    // checkpoint the server could not store), which is not this chunk's.
    if (writer_) close_stream();
    for (int attempt = 0; !g_stopping || attempt == 0; ++attempt) {
      if (!writer_) open_stream();
      const bool written = writer_->Write(c);
      const grpc::Status status = close_stream();
      if (written && status.ok()) return;
      if (status.error_code() == grpc::StatusCode::FAILED_PRECONDITION ||
          status.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
        // The lease is not ours any more (it expired and the job went to another worker), or the
        // server will never take this chunk: retrying cannot help.
        spdlog::warn("job {}: the server refused the result: {}", ex_.lease().job_id(),
                     status.error_message());
        return;
      }
      const int wait_s = std::min(30, 1 << std::min(attempt, 5));
      spdlog::warn("job {}: cannot deliver the result, retrying in {} s", ex_.lease().job_id(),
                   wait_s);
      std::this_thread::sleep_for(std::chrono::seconds(wait_s));
    }
  }
  void run() {
    const auto spec = wire::to_discharge_spec(ex_.spec());
    const int threads = ex_.spec().has_threads() ? ex_.spec().threads() : threads_;
    spdlog::info("job {}: running (R = {} cm, beta = {} deg, {} beads, {} threads)",
                 ex_.lease().job_id(), spec.simulation.silo.orifice_radius_cm,
                 spec.simulation.silo.hopper_angle_deg, spec.fill.bead_count, threads);
    v1::ResultChunk last;
    last_checkpoint_ = std::chrono::steady_clock::now();
    try {
      protocol::DischargeResult result;
      std::string_view resume_from = ex_.checkpoint().state();
      if (!resume_from.empty()) {
        spdlog::info("job {}: resuming from its checkpoint at step {} (t = {:.4f} s)",
                     ex_.lease().job_id(), ex_.checkpoint().step(), ex_.checkpoint().sim_time_s());
      }
      try {
        result = protocol::run_discharge(spec, threads, this, resume_from);
      } catch (const dem::CheckpointError& e) {
        // The work is not lost, only the time: start over.
        spdlog::warn("job {}: {}; starting from the beginning", ex_.lease().job_id(), e.what());
        result = protocol::run_discharge(spec, threads, this);
      }
      if (result.end == protocol::DischargeEnd::kCancelled && stopping()) {
        // Told to stop, not cancelled: the lease goes back and the job resumes elsewhere from
        // the checkpoint just sent. No result: the run is not finished.
        last.set_given_back("worker " + conn_.worker_id + " stopped");
        spdlog::info("job {}: stopped at step {}; giving its lease back", ex_.lease().job_id(),
                     result.steps);
      } else {
        *last.mutable_report() = wire::to_run_report(spec, result);
        spdlog::info("job {}: {} (Q = {:.0f} beads/s)", ex_.lease().job_id(),
                     protocol::to_string(result.end), result.flow.mean_beads_per_s);
      }
    } catch (const std::exception& e) {
      // Within the server's limit on an upload's strings (wire/field_limits.h).
      last.set_failure(std::string(e.what()).substr(0, 4096));
      spdlog::error("job {}: failed: {}", ex_.lease().job_id(), e.what());
    }
    if (!cancelled_) finish(last);
    close_stream();
    done_ = true;
  }

  // SIGTERM or SIGINT reached the worker, and the server has not cancelled the job.
  bool stopping() const { return g_stopping && !cancelled_; }

  const Connection& conn_;
  v1::Execute ex_;
  int threads_;
  std::atomic<bool> cancelled_{false}, done_{false};
  std::mutex mutex_;
  v1::Progress last_progress_;
  std::chrono::steady_clock::time_point last_sent_{}, last_checkpoint_{}, last_profile_{};
  std::unique_ptr<grpc::ClientContext> context_;
  v1::UploadResponse response_;
  std::unique_ptr<grpc::ClientWriter<v1::ResultChunk>> writer_;
  std::thread thread_;
};

std::string read_token(const std::string& file) {
  if (file.empty()) {
    const char* t = std::getenv("SILOFLOW_TOKEN");
    return t ? t : "";
  }
  std::ifstream in(file);
  std::string token;
  in >> token;
  return token;
}

}  // namespace

int main(int argc, char** argv) {
  std::string server = "127.0.0.1:7421", token_file, worker_id, tls_ca;
  Connection conn;
  int threads = 1, slots = 1;
  CLI::App app{"siloflow-worker: runs siloflow jobs leased from a siloflowd server"};
  app.add_option("--server", server, "HOST:PORT of siloflowd");
  app.add_option("--token-file", token_file,
                 "File holding this worker's token "
                 "(default: $SILOFLOW_TOKEN)");
  app.add_option("--threads", threads, "Engine threads per job")->check(CLI::Range(1, 256));
  app.add_option("--slots", slots, "Jobs at once")->check(CLI::Range(1, 64));
  app.add_option("--tls-ca", tls_ca,
                 "Talk TLS to the server, trusting this PEM file (or 'system': the system's "
                 "certificate authorities)");
  app.add_option("--worker-id", worker_id, "Name in the server's log (default host-pid)");
  app.add_option("--checkpoint-interval", conn.checkpoint_interval_s,
                 "Seconds (wall clock) between checkpoints of a running job; 0: none")
      ->check(CLI::Range(0.0, 86400.0));
  CLI11_PARSE(app, argc, argv);
  if (worker_id.empty()) {
    char host[256] = "worker";
    gethostname(host, sizeof host - 1);
    worker_id = std::string(host) + "-" + std::to_string(getpid());
  }
  conn.worker_id = worker_id;
  conn.token = read_token(token_file);
  if (conn.token.empty()) {
    std::fprintf(stderr, "siloflow-worker: no token: give --token-file or set SILOFLOW_TOKEN\n");
    return 2;
  }
  try {
    conn.channel = wire::open_channel(server, tls_ca);  // room for an Execute with a checkpoint
  } catch (const std::exception& e) {
    std::fprintf(stderr, "siloflow-worker: %s\n", e.what());
    return 2;
  }
  conn.stub = v1::SiloflowWorker::NewStub(conn.channel);
  signal(SIGTERM, [](int) { g_stopping = true; });
  signal(SIGINT, [](int) { g_stopping = true; });
  spdlog::info("siloflow-worker {} serving {} with {} slot(s) x {} thread(s)", worker_id, server,
               slots, threads);

  std::map<std::string, std::unique_ptr<JobRunner>> running;  // by lease id
  int failures = 0;
  while (!g_stopping) {
    for (auto it = running.begin(); it != running.end();) {
      it = it->second->done() ? running.erase(it) : std::next(it);
    }
    v1::SyncRequest req;
    req.set_worker_id(worker_id);
    req.set_threads(threads);
    req.set_free_slots(slots - static_cast<int>(running.size()));
    for (auto& [id, job] : running) {
      *req.add_executing() = job->lease();
      *req.add_progress() = job->progress();
    }
    grpc::ClientContext ctx;
    conn.authorize(ctx);
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::SyncResponse resp;
    const auto status = conn.stub->Synchronize(&ctx, req, &resp);
    if (!status.ok()) {
      // Keep the jobs running; try again with back-off.
      const int wait_ms = std::min(10000, 250 << std::min(failures++, 6));
      spdlog::warn("no sync with {}: {} ({}); retrying in {} ms", server, status.error_message(),
                   static_cast<int>(status.error_code()), wait_ms);
      if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED ||
          status.error_code() == grpc::StatusCode::PERMISSION_DENIED) {
        return 2;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
      continue;
    }
    failures = 0;
    for (const auto& lease : resp.cancel()) {
      if (auto it = running.find(lease.lease_id()); it != running.end()) {
        spdlog::info("job {}: cancelled", lease.job_id());
        it->second->cancel();
      }
    }
    for (const auto& ex : resp.execute()) {
      running.emplace(ex.lease().lease_id(), std::make_unique<JobRunner>(conn, ex, threads));
    }
    if (!running.empty()) {
      std::this_thread::sleep_for(
          std::chrono::milliseconds(std::clamp<std::int64_t>(resp.next_sync_after_ms(), 50, 5000)));
    }
  }
  spdlog::info("siloflow-worker {} stopping", worker_id);
  running.clear();  // each runner checkpoints, gives its lease back and is joined
  return 0;
}
