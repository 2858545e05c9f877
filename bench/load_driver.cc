// A load driver for siloflowd: N concurrent clients for a bounded time, each a loop of the calls a
// lab makes (query the stored runs by β, R, ε, μ_w; submit new work and cancel it; submit work that
// is already queued; look at a job; watch one), with the latency of every call. Prints one line per
// method: calls, calls per second, p50 and p99 in ms, and the errors by status code.
//
//   load_driver prepare --db runs.sqlite --runs 100000      a store of synthetic runs to query
//   load_driver run --server 127.0.0.1:7421 --token TOKEN --clients 64 --seconds 30
//   load_driver run ... --calls-per-second 2     each client at a Poisson rate (an open loop)
//
// Closed loop (the default) measures the server's saturation: each client calls again as soon as
// it is answered, so p99 ≈ clients / throughput. An open loop is a lab's users: each client calls
// at its own rate whatever the answers, and a call is timed from when it was due, so a server
// that falls behind shows in the latencies (no coordinated omission).
//
// The runs of `prepare` are real RunReport messages (resolved parameters over a grid of β, R, ε,
// μ_w, seeds, a flow rate with 20 blocks) stored by the store itself, so the queries meet the
// indexes and row sizes of a real store. It is a benchmark, not a test: record its figures in
// tests/RELIABILITY.md with the command and the machine.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "siloflow/v1/siloflow.grpc.pb.h"
#include "storage/run_store.h"
#include "wire/spec_convert.h"

namespace {

using namespace siloflow;
using Clock = std::chrono::steady_clock;

v1::RunReport synthetic_run(int i) {
  protocol::DischargeSpec spec;
  auto& silo = spec.simulation.silo;
  silo.hopper_angle_deg = 15.0 * (i % 5);
  silo.orifice_radius_cm = 0.8 + 0.1 * ((i / 5) % 20);
  silo.gap_over_d = 1.05 + 0.05 * ((i / 100) % 5);
  spec.simulation.material.plate_friction = 0.2 * ((i / 500) % 5);
  spec.simulation.seed = static_cast<std::uint64_t>(i);
  v1::RunReport r;
  r.set_engine_version("load");
  r.set_seed(spec.simulation.seed);
  *r.mutable_parameters() = wire::to_job_spec(spec, 0);
  r.mutable_discharge()->set_ended_by("measured");
  auto* flow = r.mutable_flow_rate();
  const double q = 3000.0 + 4000.0 * silo.orifice_radius_cm;
  flow->set_mean_beads_per_s(q);
  flow->set_std_beads_per_s(0.03 * q);
  flow->set_complete(true);
  for (int b = 0; b < 20; ++b) {
    auto* block = flow->add_blocks();
    block->set_index(b);
    block->set_t_start_s(0.1 * b);
    block->set_t_end_s(0.1 * (b + 1));
    block->set_rate_beads_per_s(q * (1.0 + 0.01 * ((b * 7 + i) % 5 - 2)));
  }
  return r;
}

int prepare(const std::string& db, int runs) {
  storage::RunStore store(db);
  const auto start = Clock::now();
  storage::Transaction t(store.database());
  for (int i = 0; i < runs; ++i)
    store.insert_within(synthetic_run(i), "load-" + std::to_string(i), "load");
  t.commit();
  std::printf("prepared %d runs in %s in %.1f s\n", runs, db.c_str(),
              std::chrono::duration<double>(Clock::now() - start).count());
  return 0;
}

// Latencies and errors of one method, merged from every client.
struct MethodStats {
  std::vector<double> ms;
  std::map<int, int> errors;  // grpc::StatusCode -> count
};

class Load {
 public:
  Load(std::string server, std::string token, int clients, double calls_per_second)
      : server_(std::move(server)),
        token_(std::move(token)),
        clients_(clients),
        calls_per_second_(calls_per_second) {}

  void run(double seconds) {
    const Clock::time_point end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                     std::chrono::duration<double>(seconds));
    std::vector<std::thread> threads;
    for (int c = 0; c < clients_; ++c) threads.emplace_back([this, c, end] { client(c, end); });
    for (auto& t : threads) t.join();
    for (auto& [method, st] : stats_) {
      std::sort(st.ms.begin(), st.ms.end());
      // The latencies by name, not the structured binding: C++20 lets a lambda capture a binding,
      // clang 14 does not yet.
      const std::vector<double>& ms = st.ms;
      auto pct = [&ms](double p) {
        return ms.empty() ? 0.0 : ms[std::min(ms.size() - 1, std::size_t(p * ms.size()))];
      };
      std::string errors;
      for (const auto& [code, n] : st.errors)
        errors += std::to_string(code) + ":" + std::to_string(n) + " ";
      std::printf("method=%-12s calls=%-7zu rps=%-8.1f p50_ms=%-7.2f p99_ms=%-7.2f errors=%s\n",
                  method.c_str(), st.ms.size(), st.ms.size() / seconds, pct(0.50), pct(0.99),
                  errors.empty() ? "0" : errors.c_str());
    }
  }

 private:
  void record(const std::string& method, Clock::time_point start, const grpc::Status& s) {
    // The first call of a round is timed from when the round was due.
    const double ms =
        std::chrono::duration<double, std::milli>(Clock::now() - start).count() + late_ms_;
    late_ms_ = 0;
    std::lock_guard lock(mutex_);
    auto& st = stats_[method];
    st.ms.push_back(ms);
    if (!s.ok()) ++st.errors[s.error_code()];
  }
  std::unique_ptr<grpc::ClientContext> context() const {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->AddMetadata("authorization", "Bearer " + token_);
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    return ctx;
  }
  static v1::JobSpec small_job(std::uint64_t seed) {
    v1::JobSpec spec;
    spec.set_width_cm(3.0);
    spec.set_orifice_radius_cm(0.4);
    spec.set_bead_count(500);
    spec.set_blocks(2);
    spec.set_seed(seed);
    return spec;
  }

  void client(int c, Clock::time_point end) {
    // A channel per client, as separate users' CLIs would have.
    auto channel = grpc::CreateChannel(server_, grpc::InsecureChannelCredentials());
    auto stub = v1::Siloflow::NewStub(channel);
    std::mt19937_64 rng(1000 + c);
    std::uniform_int_distribution<int> pick(0, 99);
    std::exponential_distribution<double> gap_s(calls_per_second_ > 0 ? calls_per_second_ : 1.0);
    Clock::time_point due = Clock::now();
    std::uint64_t n = 0;
    while (Clock::now() < end) {
      if (calls_per_second_ > 0) {
        due +=
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(gap_s(rng)));
        std::this_thread::sleep_until(due);
        late_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - due).count();
      }
      const int p = pick(rng);
      if (p < 40) {
        query(*stub, rng);
      } else if (p < 60) {
        submit_and_cancel(*stub, (static_cast<std::uint64_t>(c) << 32) | ++n);
      } else if (p < 75) {
        submit_twin(*stub, c, ++n);
      } else if (p < 90) {
        get_job(*stub);
      } else {
        watch_first_event(*stub);
      }
    }
  }
  void query(v1::Siloflow::Stub& stub, std::mt19937_64& rng) {
    v1::QueryRunsRequest q;
    const double beta = 15.0 * (rng() % 5), r = 0.8 + 0.1 * (rng() % 20);
    q.mutable_hopper_angle_deg()->set_lo(beta);
    q.mutable_hopper_angle_deg()->set_hi(beta);
    q.mutable_orifice_radius_cm()->set_lo(r);
    q.mutable_orifice_radius_cm()->set_hi(r + 0.25);
    q.mutable_gap_over_d()->set_lo(1.05);
    q.mutable_gap_over_d()->set_hi(1.15);
    q.mutable_plate_friction()->set_lo(0.0);
    q.mutable_plate_friction()->set_hi(0.5);
    q.set_page_size(100);
    v1::QueryRunsResponse out;
    const auto start = Clock::now();
    auto ctx = context();
    record("QueryRuns", start, stub.QueryRuns(ctx.get(), q, &out));
  }
  void submit_and_cancel(v1::Siloflow::Stub& stub, std::uint64_t seed) {
    v1::SubmitRequest req;
    req.set_request_id("load-new-" + std::to_string(seed));
    *req.mutable_spec() = small_job(seed);
    v1::Job job;
    auto start = Clock::now();
    auto ctx = context();
    const auto s = stub.Submit(ctx.get(), req, &job);
    record("Submit", start, s);
    if (!s.ok()) return;
    v1::JobRef ref;
    ref.set_job_id(job.job_id());
    start = Clock::now();
    auto cancel = context();
    v1::Job after;
    record("Cancel", start, stub.Cancel(cancel.get(), ref, &after));
  }
  // The same work as a queued job, with a new request id: deduplicated onto it.
  void submit_twin(v1::Siloflow::Stub& stub, int c, std::uint64_t n) {
    v1::SubmitRequest req;
    req.set_request_id("load-twin-" + std::to_string(c) + "-" + std::to_string(n));
    *req.mutable_spec() = small_job(1);
    v1::Job job;
    const auto start = Clock::now();
    auto ctx = context();
    const auto s = stub.Submit(ctx.get(), req, &job);
    record("SubmitTwin", start, s);
    if (s.ok()) twin_job_id_ = job.job_id();
  }
  void get_job(v1::Siloflow::Stub& stub) {
    const std::string id = twin_job_id_;
    if (id.empty()) return;
    v1::JobRef ref;
    ref.set_job_id(id);
    v1::Job job;
    const auto start = Clock::now();
    auto ctx = context();
    record("Get", start, stub.Get(ctx.get(), ref, &job));
  }
  // A watch's first event (the job's state): what a `siloflow watch` shows first.
  void watch_first_event(v1::Siloflow::Stub& stub) {
    const std::string id = twin_job_id_;
    if (id.empty()) return;
    v1::JobRef ref;
    ref.set_job_id(id);
    const auto start = Clock::now();
    auto ctx = context();
    auto reader = stub.Watch(ctx.get(), ref);
    v1::JobEvent e;
    const bool got = reader->Read(&e);
    ctx->TryCancel();
    const auto s = reader->Finish();
    record("Watch", start,
           got ? grpc::Status::OK
               : (s.ok() ? grpc::Status(grpc::StatusCode::UNKNOWN, "no event") : s));
  }

  std::string server_, token_;
  int clients_;
  double calls_per_second_;  // per client; 0: a closed loop
  std::mutex mutex_;
  std::map<std::string, MethodStats> stats_;
  // The queued job the twins attach to, as this client's last twin submit was answered.
  inline static thread_local std::string twin_job_id_;
  // How late this client's current round started against its schedule (open loop only).
  inline static thread_local double late_ms_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"load_driver: concurrent clients against siloflowd, latency per method"};
  app.require_subcommand(1);
  std::string db, server = "127.0.0.1:7421", token;
  int runs = 100000, clients = 64;
  double seconds = 30.0, calls_per_second = 0.0;
  auto* prep = app.add_subcommand("prepare", "Write a store of synthetic runs to query");
  prep->add_option("--db", db, "The SQLite store to write")->required();
  prep->add_option("--runs", runs, "How many runs");
  auto* load = app.add_subcommand("run", "Run the clients against a server");
  load->add_option("--server", server, "HOST:PORT");
  load->add_option("--token", token, "A user's token")->required();
  load->add_option("--clients", clients, "Concurrent clients");
  load->add_option("--seconds", seconds, "How long");
  load->add_option("--calls-per-second", calls_per_second,
                   "Each client's rate of rounds (Poisson); 0: call again when answered")
      ->check(CLI::Range(0.0, 1000.0));
  CLI11_PARSE(app, argc, argv);
  if (*prep) return prepare(db, runs);
  Load(server, token, clients, calls_per_second).run(seconds);
  return 0;
}
