// The service for real: siloflowd and siloflow-worker processes on loopback (free ports), a real
// SQLite file, the CLI and the gRPC API. Each test starts its own server and stops it.
#include "tests/integration/cluster.h"

#include <cstdio>

namespace {

using namespace siloflow::testing;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using siloflow::v1::Siloflow;
using siloflow::v1::SiloflowWorker;

TEST_F(Cluster, SubmitWatchStoreAndQuery) {
  start_worker();
  const auto sub =
      cli("submit --width 3cm --radius 0.4cm --beads 500 --reinject --blocks 4 "
          "--settle-time 0.05s --json");
  ASSERT_EQ(sub.status, 0) << sub.out;
  const auto job_id = nlohmann::json::parse(sub.out)["job_id"].get<std::string>();
  const auto watched = cli("watch " + job_id + " --json");
  ASSERT_EQ(watched.status, 0) << watched.out;
  // Events in order: the state first, progress and the four blocks, then the result.
  std::vector<nlohmann::json> events;
  std::istringstream lines(watched.out);
  for (std::string l; std::getline(lines, l);) events.push_back(nlohmann::json::parse(l));
  ASSERT_GE(events.size(), 6u);
  EXPECT_TRUE(events.front().contains("state"));
  EXPECT_TRUE(events.back().contains("result"));
  int blocks = 0, profiles = 0;
  for (const auto& e : events) {
    blocks += e.contains("block");
    if (e.contains("profile")) {
      ++profiles;
      EXPECT_EQ(e["profile"]["x_over_r"].size(), 20u) << "the report's 20 velocity bins";
      EXPECT_EQ(e["profile"]["phi"].size(), 20u);
    }
  }
  EXPECT_EQ(blocks, 4);
  EXPECT_GE(profiles, 1) << "profile snapshots stream with the blocks";
  // A number, as in the rows (protobuf's JSON mapping alone would write a 64-bit id as text).
  const auto run_id = std::to_string(events.back()["result"]["summary"]["run_id"].get<long long>());
  const auto runs = cli("runs --beta 0 --radius 4mm --gap 1.1d --wall-friction 0.23 --json");
  ASSERT_EQ(runs.status, 0) << runs.out;
  const auto found = nlohmann::json::parse(runs.out);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(std::to_string(found[0]["run_id"].get<long long>()), run_id);
  // Every column a local query gives, a remote one gives, with the same names and values.
  EXPECT_EQ(found[0]["width_cm"], 3.0);
  EXPECT_EQ(found[0]["bead_count"], 500);
  EXPECT_EQ(found[0]["seed"], 1);
  EXPECT_EQ(found[0]["owner"], "ana");
  EXPECT_EQ(found[0]["blocks_measured"], 4);
  const auto shown = cli("show " + run_id + " --json");
  ASSERT_EQ(shown.status, 0);
  const auto whole = nlohmann::json::parse(shown.out);
  EXPECT_EQ(whole["report"]["flow_rate"]["blocks"].size(), 4u);
  EXPECT_DOUBLE_EQ(whole["report"]["parameters"]["orifice_radius_cm"].get<double>(), 0.4);
  EXPECT_EQ(whole["summary"], found[0]);
}

TEST_F(Cluster, IdempotentSubmitAndIdenticalWorkDoneOnce) {
  siloflow::v1::SubmitRequest req;
  req.set_request_id("same-request");
  *req.mutable_spec() = tiny();
  siloflow::v1::Job a, b, c, d;
  ASSERT_TRUE(call_submit("tok-ana", req, &a).ok());
  ASSERT_TRUE(call_submit("tok-ana", req, &b).ok());
  EXPECT_EQ(a.job_id(), b.job_id());
  req.set_request_id("another-request");  // same spec, other user: attached to the same job
  ASSERT_TRUE(call_submit("tok-ben", req, &c).ok());
  EXPECT_EQ(a.job_id(), c.job_id());
  // `jobs --mine` means the token's user, whatever $USER says (a shared lab account).
  ::setenv("USER", "ben", 1);
  const auto anas = nlohmann::json::parse(cli("jobs --mine --json", "tok-ana").out);
  ASSERT_EQ(anas.size(), 1u);
  EXPECT_EQ(anas[0]["job_id"], a.job_id());
  EXPECT_EQ(anas[0]["owner"], "ana");
  ::setenv("USER", "ana", 1);
  EXPECT_EQ(nlohmann::json::parse(cli("jobs --mine --json", "tok-ben").out).size(), 0u);
  start_worker();
  const auto done = wait_for(a.job_id(), 60s);
  ASSERT_EQ(done.state(), siloflow::v1::JOB_STATE_SUCCEEDED) << done.message();
  req.set_request_id("third-request");  // finished: answered from the store
  ASSERT_TRUE(call_submit("tok-ben", req, &d).ok());
  EXPECT_EQ(d.job_id(), a.job_id());
  EXPECT_EQ(d.run_id(), done.run_id());
}

TEST_F(Cluster, SweepCreatesTheProductAndFinishesWithItsRuns) {
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", "Bearer tok-ana");
  siloflow::v1::SweepRequest req;
  req.set_request_id("sweep-1");
  *req.mutable_base() = tiny(2);
  req.add_hopper_angle_deg(0.0);
  req.add_hopper_angle_deg(30.0);
  req.add_orifice_radius_cm(0.35);
  req.add_orifice_radius_cm(0.45);
  req.add_gap_over_d(1.1);
  req.add_plate_friction(0.23);
  siloflow::v1::Sweep sweep;
  ASSERT_TRUE(stub_->SubmitSweep(&ctx, req, &sweep).ok());
  ASSERT_EQ(sweep.job_ids_size(), 4);
  start_worker();
  start_worker();
  for (const auto& id : sweep.job_ids()) {
    const auto job = wait_for(id, 120s);
    EXPECT_EQ(job.state(), siloflow::v1::JOB_STATE_SUCCEEDED) << id << ": " << job.message();
    EXPECT_GT(job.run_id(), 0);
  }
  const auto runs = nlohmann::json::parse(cli("runs --json").out);
  EXPECT_EQ(runs.size(), 4u);

  // The server's cross-run fit: one group per (beta, gap, mu_w), each with its two radii.
  siloflow::v1::FitRequest fit_req;
  fit_req.mutable_selection()->mutable_gap_over_d()->set_lo(1.1);
  fit_req.mutable_selection()->mutable_gap_over_d()->set_hi(1.1);
  siloflow::v1::FitResponse fit;
  grpc::ClientContext fit_ctx;
  fit_ctx.AddMetadata("authorization", "Bearer tok-ben");  // anyone with a user token reads
  ASSERT_TRUE(stub_->Fit(&fit_ctx, fit_req, &fit).ok());
  ASSERT_EQ(fit.groups_size(), 2);
  for (const auto& g : fit.groups()) {
    SCOPED_TRACE(g.hopper_angle_deg());
    EXPECT_EQ(g.run_ids_size(), 2);
    ASSERT_EQ(g.runs_size(), 2);
    int matched = 0;
    for (const auto& r : runs) {
      for (const auto& fitted : g.runs()) {
        if (r["run_id"] == fitted.run_id()) {
          ++matched;
          EXPECT_EQ(r["flow_rate_mean_beads_per_s"].get<double>(), fitted.measured_beads_per_s());
        }
      }
    }
    EXPECT_EQ(matched, 2);
    // v_c(R) = sqrt(2 gamma g R) has one parameter, so two radii fit it; gamma is the free-fall
    // height in units of R, of order one (the paper finds 0.3 to 3): (0.1, 10) catches a unit slip.
    ASSERT_TRUE(g.has_gamma()) << g.DebugString();
    EXPECT_GT(g.gamma().value(), 0.1);
    EXPECT_LT(g.gamma().value(), 10.0);
    // phi_c(R) has three parameters: two radii cannot fit it, and the group says so.
    EXPECT_FALSE(g.has_phi_inf());
    EXPECT_GT(g.errors_size(), 0);
  }
  // A selection that matches no run gives no group.
  fit_req.mutable_selection()->mutable_hopper_angle_deg()->set_lo(60.0);
  fit_req.mutable_selection()->mutable_hopper_angle_deg()->set_hi(60.0);
  grpc::ClientContext none_ctx;
  none_ctx.AddMetadata("authorization", "Bearer tok-ana");
  ASSERT_TRUE(stub_->Fit(&none_ctx, fit_req, &fit).ok());
  EXPECT_EQ(fit.groups_size(), 0);
}

// A sweep's size is known from its lists: a million points are refused with the numbers before
// one spec is built, and a sweep counts against its owner's queue limit like single submits.
TEST_F(Cluster, SweepsAreSizedFirstAndCountAgainstTheQueueLimit) {
  kill(server_, SIGTERM);
  ASSERT_EQ(wait_exit(server_, 10s), 0);
  address_.clear();
  start_server({"--max-queued", "3"});
  auto sweep = [&](int radii, int betas, const std::string& request_id) {
    grpc::ClientContext ctx;
    ctx.AddMetadata("authorization", "Bearer tok-ana");
    ctx.set_deadline(std::chrono::system_clock::now() + 10s);
    siloflow::v1::SweepRequest req;
    req.set_request_id(request_id);
    *req.mutable_base() = tiny();
    for (int i = 0; i < radii; ++i) req.add_orifice_radius_cm(0.3 + 0.001 * i);
    for (int i = 0; i < betas; ++i) req.add_hopper_angle_deg(0.01 * i);
    siloflow::v1::Sweep out;
    return stub_->SubmitSweep(&ctx, req, &out);
  };
  const auto huge = sweep(1000, 1000, "huge");
  EXPECT_EQ(huge.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(huge.error_message(),
            "a sweep of 1000 x 1000 x 1 x 1 x 1 = 1000000 jobs is more than 10000; split it");
  const auto over = sweep(4, 1, "four");
  EXPECT_EQ(over.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << over.error_message();
  EXPECT_NE(over.error_message().find("limit of 3"), std::string::npos) << over.error_message();
  EXPECT_TRUE(sweep(3, 1, "three").ok());
  siloflow::v1::SubmitRequest one;
  *one.mutable_spec() = tiny();
  one.mutable_spec()->set_seed(7);
  siloflow::v1::Job job;
  EXPECT_EQ(call_submit("tok-ana", one, &job).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(call_submit("tok-ben", one, &job).ok()) << "the limit is per owner";
}

TEST_F(Cluster, CancelStopsTheWorkerAndOnlyTheOwnerMayCancel) {
  start_worker();
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny(64);
  req.mutable_spec()->set_max_discharge_time_s(60);
  siloflow::v1::Job job;
  ASSERT_TRUE(call_submit("tok-ana", req, &job).ok());
  for (int i = 0; i < 100 && get(job.job_id()).state() != siloflow::v1::JOB_STATE_RUNNING; ++i) {
    std::this_thread::sleep_for(100ms);
  }
  const auto refused = cli("cancel " + job.job_id(), "tok-ben");
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.out.find("only its owner or an admin"), std::string::npos) << refused.out;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(cli("cancel " + job.job_id()).status, 0);
  EXPECT_EQ(get(job.job_id()).state(), siloflow::v1::JOB_STATE_CANCELLED);
  // The worker hears of it at its next sync and stops: the log says so within about a second.
  bool stopped = false;
  while (!stopped && std::chrono::steady_clock::now() - t0 < 5s) {
    const std::string text = file_text(dir_ / "worker.log");
    stopped = text.find("job " + job.job_id() + ": cancelled") != std::string::npos;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(stopped);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
}

TEST_F(Cluster, RefusesBadTokensAndWrongRoles) {
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny();
  siloflow::v1::Job job;
  EXPECT_EQ(call_submit("", req, &job).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call_submit("tok-nobody", req, &job).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call_submit("tok-w", req, &job).error_code(), grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(Cluster, RefusesInvalidSpecsAndWritesNothing) {
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny();
  req.mutable_spec()->set_orifice_radius_cm(-1.0);
  siloflow::v1::Job job;
  const auto status = call_submit("tok-ana", req, &job);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "orifice_radius_cm must be in (0, 500] cm, got -1");
  req.mutable_spec()->set_orifice_radius_cm(0.4);
  req.mutable_spec()->set_gap_over_d(2.5);
  EXPECT_EQ(call_submit("tok-ana", req, &job).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Values a hostile probe sent: each answered at once, refused by name; none pins a thread.
  const double nan = std::nan(""), denormal = 5e-324;
  const std::pair<const char*, double> hostile[] = {{"width_cm", 1e300},
                                                    {"orifice_radius_cm", denormal},
                                                    {"fill_height_cm", nan},
                                                    {"fill_height_cm", -1},
                                                    {"fill_height_cm", 0},
                                                    {"fill_height_cm", 1e300},
                                                    {"time_step_s", nan},
                                                    {"time_step_s", 0},
                                                    {"time_step_s", -1},
                                                    {"settle_max_time_s", 1e300},
                                                    {"clog_time_s", 1e300},
                                                    {"frame_interval_s", 1e300},
                                                    {"settle_energy_per_bead_erg", denormal},
                                                    {"blocks", 2147483647},
                                                    {"beads_per_block", 2147483647},
                                                    {"skip_blocks", 2147483647},
                                                    {"bead_count", 9.2e18},
                                                    {"diameter_cm", INFINITY},
                                                    {"restitution", -INFINITY}};
  for (const auto& [field, value] : hostile) {
    SCOPED_TRACE(std::string(field) + " = " + std::to_string(value));
    siloflow::v1::SubmitRequest bad;
    *bad.mutable_spec() = tiny();
    auto* spec = bad.mutable_spec();
    const auto* f = spec->GetDescriptor()->FindFieldByName(field);
    ASSERT_NE(f, nullptr);
    const auto* r = spec->GetReflection();
    if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE) {
      r->SetDouble(spec, f, value);
    } else if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_INT32) {
      r->SetInt32(spec, f, static_cast<std::int32_t>(value));
    } else {
      r->SetInt64(spec, f, static_cast<std::int64_t>(value));
    }
    const auto refused = call_submit("tok-ana", bad, &job);
    EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << refused.error_message();
    EXPECT_NE(refused.error_message().find(field), std::string::npos) << refused.error_message();
  }
  // The cost limit covers a small time step, not only many beads: 1e-9 s over 31 s of a tiny bed.
  siloflow::v1::SubmitRequest costly;
  *costly.mutable_spec() = tiny();
  costly.mutable_spec()->set_time_step_s(1e-9);
  costly.mutable_spec()->set_max_discharge_time_s(1000);
  const auto exhausted = call_submit("tok-ana", costly, &job);
  EXPECT_EQ(exhausted.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(exhausted.error_message().find("bead-steps"), std::string::npos)
      << exhausted.error_message();
  // A label reaches other users' terminals: an escape sequence in it is refused, by byte.
  siloflow::v1::SubmitRequest escape;
  *escape.mutable_spec() = tiny();
  escape.set_label("fig. 2b\x1b[2J");
  const auto unprintable = call_submit("tok-ana", escape, &job);
  EXPECT_EQ(unprintable.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(unprintable.error_message(), "label: byte 8 is 0x1b, a control character");
  const auto jobs = nlohmann::json::parse(cli("jobs --json").out);
  EXPECT_TRUE(jobs.empty());
}

TEST_F(Cluster, AKilledWorkerLosesItsLeaseAndAnotherResumesFromItsCheckpoint) {
  // The reference: the same job, uninterrupted.
  const pid_t first = start_worker({"--checkpoint-interval", "0.2"});
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny(6);
  siloflow::v1::Job ref;
  ASSERT_TRUE(call_submit("tok-ana", req, &ref).ok());
  const auto ref_done = wait_for(ref.job_id(), 60s);
  ASSERT_EQ(ref_done.state(), siloflow::v1::JOB_STATE_SUCCEEDED);
  // The same work again (skip_cache), killed mid-run.
  req.set_skip_cache(true);
  siloflow::v1::Job job;
  ASSERT_TRUE(call_submit("tok-ana", req, &job).ok());
  // Killed once it has saved a checkpoint past the opening (t > settle_max_time_s = 0.05 s).
  siloflow::v1::Job seen;
  for (int i = 0; i < 300; ++i) {
    seen = get(job.job_id());
    if (seen.checkpoint_sim_time_s() > 0.06 || seen.state() >= siloflow::v1::JOB_STATE_SUCCEEDED) {
      break;
    }
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(seen.state(), siloflow::v1::JOB_STATE_RUNNING) << "killed too late to test a resume";
  ASSERT_GT(seen.checkpoint_step(), 0);
  kill(first, SIGKILL);
  waitpid(first, nullptr, 0);
  workers_.clear();
  start_worker();
  const auto done = wait_for(job.job_id(), 90s);
  ASSERT_EQ(done.state(), siloflow::v1::JOB_STATE_SUCCEEDED) << done.message();
  EXPECT_EQ(done.attempts(), 2);
  const std::string text = file_text(dir_ / "worker.log");
  EXPECT_NE(text.find("job " + job.job_id() + ": resuming from its checkpoint at step"),
            std::string::npos)
      << text;
  const auto a =
      nlohmann::json::parse(cli("show " + std::to_string(ref_done.run_id()) + " --json").out);
  const auto b =
      nlohmann::json::parse(cli("show " + std::to_string(done.run_id()) + " --json").out);
  // The resumed run continues the same trajectory: the uninterrupted run's result exactly.
  EXPECT_EQ(a["report"]["flow_rate"]["blocks"], b["report"]["flow_rate"]["blocks"]);
  EXPECT_EQ(a["report"]["fit"], b["report"]["fit"]);
  EXPECT_EQ(a["report"]["steps"], b["report"]["steps"]);
}

// systemd's stop, a reboot and Slurm's time limit send SIGTERM: a stop, not a cancel. The worker
// sends a last checkpoint, gives the lease back and exits 0; the job is queued again at once with
// no attempt spent and no run stored, and the next worker resumes it.
TEST_F(Cluster, ATerminatedWorkerGivesItsJobBackAndAnotherResumesIt) {
  const pid_t first = start_worker({"--checkpoint-interval", "0"});  // only the last checkpoint
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny(24);
  siloflow::v1::Job job;
  ASSERT_TRUE(call_submit("tok-ana", req, &job).ok());
  for (int i = 0; i < 300 && get(job.job_id()).state() != siloflow::v1::JOB_STATE_RUNNING; ++i) {
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(get(job.job_id()).state(), siloflow::v1::JOB_STATE_RUNNING);
  std::this_thread::sleep_for(1500ms);  // into the run
  kill(first, SIGTERM);
  EXPECT_EQ(wait_exit(first, 30s), 0) << "a stopped worker exits 0";
  workers_.clear();
  const auto back = get(job.job_id());
  EXPECT_EQ(back.state(), siloflow::v1::JOB_STATE_QUEUED) << back.message();
  EXPECT_EQ(back.attempts(), 0) << "a lease given back is not a lost attempt";
  EXPECT_GT(back.checkpoint_step(), 0) << "the last checkpoint came with the stop";
  EXPECT_NE(back.message().find("stopped"), std::string::npos) << back.message();
  EXPECT_TRUE(nlohmann::json::parse(cli("runs --json").out).empty()) << "no partial run stored";
  start_worker();
  const auto done = wait_for(job.job_id(), 120s);
  ASSERT_EQ(done.state(), siloflow::v1::JOB_STATE_SUCCEEDED) << done.message();
  EXPECT_EQ(done.attempts(), 1);
  const std::string text = file_text(dir_ / "worker.log");
  EXPECT_NE(text.find("job " + job.job_id() + ": resuming from its checkpoint at step"),
            std::string::npos)
      << text;
  const auto runs = nlohmann::json::parse(cli("runs --json").out);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["state"], "measured");
  EXPECT_EQ(runs[0]["blocks_measured"], 24);
}

// The server's store on a full disk, made with a file-size limit on the server process
// (prlimit: no root needed; siloflowd ignores SIGXFSZ, so a write past it fails as on a full
// disk). A finished run arrives while nothing can be written: every call is answered, the worker
// keeps its result and retries, reads go on, the health status says why, and once space returns
// the run lands with nothing lost and no attempt spent.
TEST_F(Cluster, AFullDiskIsAnsweredAndNothingStoredIsLost) {
  start_worker();
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny();
  siloflow::v1::Job first;
  ASSERT_TRUE(call_submit("tok-ana", req, &first).ok());
  ASSERT_EQ(wait_for(first.job_id(), 60s).state(), siloflow::v1::JOB_STATE_SUCCEEDED);
  req.mutable_spec()->set_seed(5);
  siloflow::v1::Job job;
  ASSERT_TRUE(call_submit("tok-ana", req, &job).ok());
  for (int i = 0; i < 300 && get(job.job_id()).state() != siloflow::v1::JOB_STATE_RUNNING; ++i) {
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(get(job.job_id()).state(), siloflow::v1::JOB_STATE_RUNNING);

  // The disk fills: no file of the server's may grow, nor be written at all.
  rlimit full{0, RLIM_INFINITY};
  ASSERT_EQ(prlimit(server_, RLIMIT_FSIZE, &full, nullptr), 0) << std::strerror(errno);
  siloflow::v1::SubmitRequest other = req;
  other.mutable_spec()->set_seed(7);
  siloflow::v1::Job refused;
  const auto status = call_submit("tok-ana", other, &refused);  // answered within 10 s
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
  EXPECT_NE(status.error_message().find("run store"), std::string::npos) << status.error_message();
  const auto said = cli("config");
  EXPECT_EQ(said.status, 1) << said.out;
  EXPECT_NE(said.out.find("server store NOT WRITABLE"), std::string::npos) << said.out;
  // Reads go on: the stored run and the queue.
  const auto listed = cli("runs --json");
  ASSERT_EQ(listed.status, 0) << listed.out;
  EXPECT_EQ(nlohmann::json::parse(listed.out).size(), 1u);
  EXPECT_EQ(get(first.job_id()).state(), siloflow::v1::JOB_STATE_SUCCEEDED);
  // The run finishes while the disk is full: its upload is refused, and the worker keeps it.
  auto worker_log = [&] { return file_text(dir_ / "worker.log"); };
  for (int i = 0;
       i < 900 && worker_log().find("cannot deliver the result, retrying") == std::string::npos;
       ++i) {
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_NE(worker_log().find("cannot deliver the result, retrying"), std::string::npos)
      << worker_log();
  EXPECT_EQ(get(job.job_id()).state(), siloflow::v1::JOB_STATE_RUNNING) << "nothing can change";

  // Space returns: within a probe's period the store takes writes, and the retried result lands.
  rlimit room{RLIM_INFINITY, RLIM_INFINITY};
  ASSERT_EQ(prlimit(server_, RLIMIT_FSIZE, &room, nullptr), 0) << std::strerror(errno);
  const auto done = wait_for(job.job_id(), 90s);
  EXPECT_EQ(done.state(), siloflow::v1::JOB_STATE_SUCCEEDED) << done.message();
  EXPECT_EQ(done.attempts(), 1) << "the store's outage must not cost the job an attempt";
  // The next probe (every 2 s) marks the store writable again; the retried upload may land first.
  int said_writable = 1;
  for (int i = 0; i < 50 && said_writable != 0; ++i) {
    said_writable = cli("config").status;
    if (said_writable != 0) std::this_thread::sleep_for(200ms);
  }
  EXPECT_EQ(said_writable, 0) << "the store was not marked writable again within 10 s";
  ASSERT_TRUE(call_submit("tok-ana", other, &refused).ok());

  kill(server_, SIGTERM);
  EXPECT_EQ(wait_exit(server_, 10s), 0) << "siloflowd should stop on SIGTERM after the outage";
  server_ = 0;
  EXPECT_EQ(sql_scalar("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(sql_scalar("SELECT COUNT(*) FROM runs"), "2");
}

// A worker's upload for a lease it does not hold is refused with the reason, and so is a request
// whose fields are too large; neither is echoed back whole, and the server answers the next call
// at once.
TEST_F(Cluster, RefusesForgedUploadsAndOversizedFields) {
  auto channel = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
  auto worker = SiloflowWorker::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", "Bearer tok-w");
  ctx.set_deadline(std::chrono::system_clock::now() + 10s);
  siloflow::v1::UploadResponse response;
  auto writer = worker->Upload(&ctx, &response);
  siloflow::v1::ResultChunk chunk;
  chunk.mutable_lease()->set_lease_id("0123456789abcdef");
  chunk.mutable_lease()->set_job_id("1");
  chunk.mutable_report()->mutable_discharge()->set_ended_by("measured");
  writer->Write(chunk);
  writer->WritesDone();
  const auto forged = writer->Finish();
  EXPECT_EQ(forged.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << forged.error_message();
  EXPECT_NE(forged.error_message().find("no job holds lease"), std::string::npos);
  EXPECT_FALSE(response.accepted());
  EXPECT_TRUE(nlohmann::json::parse(cli("runs --json").out).empty()) << "nothing stored";

  // The 10 MB job_id that once stalled the connection for 30 s.
  const auto start = std::chrono::steady_clock::now();
  grpc::ClientContext big;
  big.AddMetadata("authorization", "Bearer tok-ana");
  big.set_deadline(std::chrono::system_clock::now() + 10s);
  siloflow::v1::JobRef ref;
  ref.set_job_id(std::string(10 << 20, '7'));
  siloflow::v1::Job job;
  const auto refused = stub_->Get(&big, ref, &job);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(refused.error_message(), "job_id: 10485760 bytes, more than the limit of 1024");
  siloflow::v1::SubmitRequest submit;
  *submit.mutable_spec() = tiny();
  siloflow::v1::Job queued;
  ASSERT_TRUE(call_submit("tok-ana", submit, &queued).ok());
  // Generous for a loaded 2-core machine; the stall it guards against was 30 s and then 23 s.
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
  const std::string text = file_text(dir_ / "server.log");
  EXPECT_EQ(text.find("7777777777777777777777777777777777777777777777777777"), std::string::npos)
      << "the oversized id must not reach the log";
}

// Tokens would cross the network in plain text: an address other hosts reach needs TLS, or the
// operator's explicit --insecure.
TEST_F(Cluster, RefusesPlainTextOnAnAddressOtherHostsReach) {
  const std::string log = (dir_ / "public.log").string();
  const pid_t pid =
      spawn({binary("SILOFLOWD", SILOFLOWD), "--listen", "0.0.0.0:0", "--db",
             (dir_ / "other.sqlite").string(), "--tokens", (dir_ / "tokens.txt").string()},
            log);
  EXPECT_EQ(wait_exit(pid, 10s), 2);
  const std::string text = file_text(log);
  EXPECT_NE(text.find("--tls-cert and --tls-key, or --insecure"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir_ / "other.sqlite")) << "refused before anything was opened";
}

TEST_F(Cluster, AKilledServerRestartsWithItsRunsAndQueue) {
  start_worker();
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny();
  siloflow::v1::Job done_job;
  ASSERT_TRUE(call_submit("tok-ana", req, &done_job).ok());
  const auto done = wait_for(done_job.job_id(), 60s);
  ASSERT_EQ(done.state(), siloflow::v1::JOB_STATE_SUCCEEDED);
  for (pid_t w : workers_) kill(w, SIGKILL), waitpid(w, nullptr, 0);
  workers_.clear();
  // The dead worker's long-poll is cancelled; give the server a moment to see it, so the next job
  // stays queued (had it been leased, its lease would expire and requeue it: also correct).
  std::this_thread::sleep_for(500ms);
  req.mutable_spec()->set_seed(99);  // other work, left queued
  siloflow::v1::Job queued;
  ASSERT_TRUE(call_submit("tok-ana", req, &queued).ok());
  kill(server_, SIGKILL);
  waitpid(server_, nullptr, 0);
  address_.clear();
  start_server();
  EXPECT_EQ(get(done_job.job_id()).state(), siloflow::v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(get(queued.job_id()).state(), siloflow::v1::JOB_STATE_QUEUED);
  const auto shown = cli("show " + std::to_string(done.run_id()) + " --json");
  EXPECT_EQ(shown.status, 0) << shown.out;
  // A watcher reattaches and sees the queued job through once a worker comes.
  start_worker();
  EXPECT_EQ(cli("watch " + queued.job_id()).status, 0);
}

TEST_F(Cluster, ServesTlsToWorkersAndTheCliAndRefusesPlainText) {
  // A self-signed certificate for the loopback address, made for this test.
  const std::string cert = (dir_ / "server.crt").string(), key = (dir_ / "server.key").string();
  const std::string openssl =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost"
      " -addext subjectAltName=IP:127.0.0.1,DNS:localhost -keyout " +
      key + " -out " + cert + " 2>/dev/null";
  ASSERT_EQ(std::system(openssl.c_str()), 0) << "openssl is needed for this test";
  kill(server_, SIGTERM);
  ASSERT_EQ(wait_exit(server_, 10s), 0);
  address_.clear();
  start_server({"--tls-cert", cert, "--tls-key", key});
  start_worker({"--tls-ca", cert});
  const auto submitted =
      cli("submit --tls-ca " + cert +
          " --width 3cm --radius 0.4cm --beads 500 --reinject --blocks 2 --settle-time 0.05s "
          "--json --watch");
  EXPECT_EQ(submitted.status, 0) << submitted.out;
  EXPECT_NE(submitted.out.find("JOB_STATE_SUCCEEDED"), std::string::npos) << submitted.out;
  // In plain text the server cannot be reached, and the CLI says where it tried.
  const auto plain = cli("jobs");
  EXPECT_EQ(plain.status, 1) << plain.out;
  EXPECT_NE(plain.out.find("cannot reach siloflowd at " + address_), std::string::npos)
      << plain.out;
  // A missing certificate file is a usage error that names it.
  const auto missing = cli("jobs --tls-ca " + (dir_ / "nope.pem").string());
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("nope.pem"), std::string::npos) << missing.out;
}

TEST_F(Cluster, LocalWorkersRunJobsAndStopWithTheServer) {
  kill(server_, SIGTERM);
  ASSERT_EQ(wait_exit(server_, 10s), 0);
  address_.clear();
  start_server({"--local-workers", "1"});
  siloflow::v1::SubmitRequest req;
  *req.mutable_spec() = tiny();
  siloflow::v1::Job job;
  ASSERT_TRUE(call_submit("tok-ana", req, &job).ok());
  EXPECT_EQ(wait_for(job.job_id(), 60s).state(), siloflow::v1::JOB_STATE_SUCCEEDED);
  const auto local = children_of(server_);
  ASSERT_EQ(local.size(), 1u) << "one local worker, a child of siloflowd";
  // SIGTERM to siloflowd stops its local workers too, and it exits 0.
  kill(server_, SIGTERM);
  EXPECT_EQ(wait_exit(server_, 10s), 0);
  server_ = 0;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (kill(local[0], 0) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_NE(kill(local[0], 0), 0) << "the local worker outlived its server";
}

// `siloflow validate` with a server configured: every point a job on the lab's server (two of
// them the same work, shared), the report read back from the server's store; a second validation
// submits the same work again and finds it all done.
TEST_F(Cluster, ValidateRunsItsPointsAsJobsOnTheServer) {
  start_worker();
  start_worker();
  const auto out = dir_ / "validation";
  const auto first = cli("validate --scale tiny --quiet --out " + out.string());
  ASSERT_EQ(first.status, 0) << first.out;
  const std::string report = file_text(out / "REPORT.md");
  // 15 points with seed 1 (13 distinct runs), then those of the claims not resolved with seed 2.
  const auto at = report.find("Runs: ");
  ASSERT_NE(at, std::string::npos) << report.substr(0, 600);
  int points = 0, repeated = 0, simulated = 0;
  ASSERT_EQ(std::sscanf(report.c_str() + at,
                        "Runs: %d points (15 with seed 1, %d repeated with further seeds for "
                        "claims not resolved), %d simulated now",
                        &points, &repeated, &simulated),
            3)
      << report.substr(at, 300);
  EXPECT_NE(report.find("taken from siloflowd at " + address_), std::string::npos);
  EXPECT_EQ(points, 15 + repeated);
  EXPECT_GT(repeated, 0);
  EXPECT_EQ(sql_scalar("SELECT COUNT(*) FROM runs"), std::to_string(simulated));
  EXPECT_FALSE(fs::exists(out / "runs.sqlite")) << "nothing run here";
  EXPECT_EQ(sql_scalar("SELECT COUNT(*) FROM jobs WHERE label LIKE 'validate tiny: fig2b, %' AND "
                       "label NOT LIKE '%, seed 2'"),
            "6");
  EXPECT_NE(sql_scalar("SELECT COUNT(*) FROM jobs WHERE label LIKE '%, seed 2'"), "0");
  EXPECT_NE(report.find("](fig2b-flow-rate.png)"), std::string::npos);
  const auto again = cli("validate --scale tiny --quiet --out " + out.string());
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(
      file_text(out / "REPORT.md").find(", 0 simulated now, " + std::to_string(points) + " taken"),
      std::string::npos);
  EXPECT_EQ(sql_scalar("SELECT COUNT(*) FROM runs"), std::to_string(simulated))
      << "no work done twice";
}

}  // namespace
