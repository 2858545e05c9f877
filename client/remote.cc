#include "client/remote.h"

#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "client/job_counts_display.h"
#include "client/json_output.h"
#include "client/progress_display.h"
#include "client/units.h"
#include "storage/job_state.h"
#include "storage/run_store.h"
#include "wire/channel_credentials.h"
#include "wire/spec_convert.h"

namespace siloflow::cli {
namespace {

const char* state_word(v1::JobState s) {
  const char* name = storage::job_state_name(s);
  return *name ? name : "unknown";
}

// Every job the request selects, page after page; the first failed call's status.
grpc::Status for_each_job(Remote& remote, v1::ListJobsRequest req,
                          const std::function<void(const v1::Job&)>& visit) {
  for (;;) {
    grpc::ClientContext ctx;
    remote.authorize(ctx);
    v1::ListJobsResponse resp;
    const auto status = remote.stub().List(&ctx, req, &resp);
    if (!status.ok()) return status;
    for (const auto& j : resp.jobs()) visit(j);
    if (resp.next_page_token().empty()) return grpc::Status::OK;
    req.set_page_token(resp.next_page_token());
  }
}

}  // namespace

void ServerOptions::add_to(CLI::App& c) {
  c.add_option("--server", server, "siloflowd HOST:PORT (default $SILOFLOW_SERVER)")
      ->group("Server");
  c.add_option("--token", token, "Your token (default $SILOFLOW_TOKEN)")->group("Server");
  c.add_option("--tls-ca", tls_ca,
               "Talk TLS, trusting this PEM file or 'system' (default $SILOFLOW_TLS_CA)")
      ->group("Server");
}

std::string config_file_path() {
  std::filesystem::path base;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) {
    base = x;
  } else if (const char* h = std::getenv("HOME"); h && *h) {
    base = std::filesystem::path(h) / ".config";
  }
  return (base / "siloflow" / "config.toml").string();
}

ServerOptions::Resolved ServerOptions::resolve() const {
  Resolved r;
  auto pick = [](const std::string& flag, const char* env, const char* key, std::string& value,
                 std::string& from) {
    if (!flag.empty()) {
      value = flag, from = "command line";
      return;
    }
    if (const char* e = std::getenv(env); e && *e) {
      value = e, from = std::string("$") + env;
      return;
    }
    const std::string path = config_file_path();
    if (!std::filesystem::exists(path)) return;
    try {
      const auto table = toml::parse_file(path);
      if (auto v = table[key].value<std::string>()) value = *v, from = path;
    } catch (const toml::parse_error& e) {
      throw UsageError(path + ": " + std::string(e.description()));
    }
  };
  pick(server, "SILOFLOW_SERVER", "server", r.server, r.server_from);
  pick(token, "SILOFLOW_TOKEN", "token", r.token, r.token_from);
  pick(tls_ca, "SILOFLOW_TLS_CA", "tls_ca", r.tls_ca, r.tls_ca_from);
  return r;
}

void JobOptions::add_to(CLI::App& c) {
  c.add_option("--priority", priority, "Higher runs first (default 0)")->group("Job");
  c.add_option("--label", label,
               "A note for people on the job(s), shown by jobs and the web view (at most 1024 "
               "bytes)")
      ->group("Job");
}

bool ServerOptions::configured() const {
  return !resolve().server.empty();
}

int config_command(const ServerOptions& o) {
  const auto r = o.resolve();
  auto masked = [](const std::string& t) {
    return t.empty() ? std::string("(none)")
                     : t.substr(0, std::min<std::size_t>(3, t.size())) + std::string(8, '*');
  };
  std::printf("server      %s%s\n",
              r.server.empty() ? "(none: queries use the local store)" : r.server.c_str(),
              r.server_from.empty() ? "" : ("   from " + r.server_from).c_str());
  std::printf("token       %s%s\n", masked(r.token).c_str(),
              r.token_from.empty() ? "" : ("   from " + r.token_from).c_str());
  std::printf("tls         %s%s\n",
              r.tls_ca.empty() ? "off (plain text)" : ("trusting " + r.tls_ca).c_str(),
              r.tls_ca_from.empty() ? "" : ("   from " + r.tls_ca_from).c_str());
  std::printf("config file %s%s\n", config_file_path().c_str(),
              std::filesystem::exists(config_file_path()) ? "" : " (absent)");
  std::printf("local store %s\n", storage::default_store_path().c_str());
  if (r.server.empty() || r.token.empty()) return 0;
  // The server's own view: whether its store takes writes, and its queue.
  Remote remote(o);
  grpc::ClientContext ctx;
  remote.authorize(ctx);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  v1::ServerStatus status;
  if (const auto s = remote.stub().GetServerStatus(&ctx, {}, &status); !s.ok()) {
    return remote.report("config", s);
  }
  std::printf("server says engine %s, store schema %d, %lld runs, %lld jobs queued, %lld running\n",
              status.engine_version().c_str(), status.schema_version(),
              static_cast<long long>(status.stored_runs()),
              static_cast<long long>(status.queued_jobs()),
              static_cast<long long>(status.active_jobs()));
  std::printf("server store %s\n", status.store_writable()
                                       ? "writable"
                                       : ("NOT WRITABLE: " + status.store_problem() +
                                          " (submits and results are refused until it is)")
                                             .c_str());
  return status.store_writable() ? 0 : 1;
}

Remote::Remote(const ServerOptions& o) {
  const auto r = o.resolve();
  address_ = r.server;
  token_ = r.token;
  if (address_.empty()) {
    throw UsageError(
        "no server: give --server HOST:PORT or set SILOFLOW_SERVER (or run "
        "`siloflow run` here, without a server)");
  }
  if (token_.empty()) throw UsageError("no token: give --token or set SILOFLOW_TOKEN");
  try {
    stub_ = v1::Siloflow::NewStub(wire::open_channel(address_, r.tls_ca));
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
}

void Remote::authorize(grpc::ClientContext& ctx) const {
  ctx.AddMetadata("authorization", "Bearer " + token_);
}

CommandError Remote::error(const grpc::Status& s) const {
  // UNAVAILABLE is also the server's own answer when its store cannot be written: its message says
  // why, and starting a server would not help.
  const bool unreachable = s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED ||
                           (s.error_code() == grpc::StatusCode::UNAVAILABLE &&
                            s.error_message().find("run store") == std::string::npos);
  if (unreachable) {
    return CommandError("cannot reach siloflowd at " + address_ + " (" + s.error_message() +
                            "); start one with `siloflowd --listen " + address_ +
                            " --db runs.sqlite --tokens tokens.txt`",
                        1);
  }
  return CommandError("the server refused: " + s.error_message(),
                      s.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? 2 : 1);
}

int Remote::report(const char* command, const grpc::Status& s) const {
  const CommandError e = error(s);
  std::fprintf(stderr, "siloflow %s: %s\n", command, e.what());
  return e.exit_code;
}

std::string new_request_id() {
  std::random_device rd;
  std::mt19937_64 gen((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ getpid());
  char buf[40];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(gen()),
                static_cast<unsigned long long>(gen()));
  return buf;
}

int submit_command(Remote& remote, const v1::SubmitRequest& request, bool json, bool watch) {
  grpc::ClientContext ctx;
  remote.authorize(ctx);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  v1::Job job;
  const auto status = remote.stub().Submit(&ctx, request, &job);
  if (!status.ok()) return remote.report("submit", status);
  if (json && !watch) {
    std::cout << nlohmann::json{{"job_id", job.job_id()}, {"state", state_word(job.state())}}.dump()
              << "\n";
  } else if (!json) {
    std::printf("job %s %s\n", job.job_id().c_str(), state_word(job.state()));
  }
  std::fflush(stdout);
  return watch ? watch_command(remote, job.job_id(), json) : 0;
}

// A sweep's jobs, followed by polling the job list: counts and an overall bar.
int watch_sweep_command(Remote& remote, const std::string& sweep_id, bool json) {
  JobCountsDisplay display(stdout, "sweep " + sweep_id, json, {{"sweep_id", sweep_id}});
  for (;;) {
    v1::ListJobsRequest req;
    req.set_sweep_id(sweep_id);
    req.set_page_size(1000);
    JobCounts counts;
    const auto status = for_each_job(remote, req, [&](const v1::Job& j) { counts.add(j.state()); });
    if (!status.ok()) return remote.report("watch", status);
    if (counts.total == 0) {
      std::fprintf(stderr, "siloflow watch: no jobs in sweep %s\n", sweep_id.c_str());
      return 1;
    }
    display.show(counts);
    if (counts.done == counts.total) return counts.unsuccessful > 0 ? 1 : 0;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
}

int watch_command(Remote& remote, const std::string& job_id, bool json) {
  // Reattach after a broken stream (server restart, network): the server sends the current state
  // first, so nothing is missed but transient progress.
  const bool terminal_display = !json && isatty(fileno(stdout));
  for (int attempt = 0;; ++attempt) {
    grpc::ClientContext ctx;
    remote.authorize(ctx);
    v1::JobRef ref;
    ref.set_job_id(job_id);
    auto reader = remote.stub().Watch(&ctx, ref);
    v1::JobEvent e;
    v1::JobState last = v1::JOB_STATE_UNSPECIFIED;
    while (reader->Read(&e)) {
      attempt = 0;
      if (e.has_state()) last = e.state().state();
      if (json) {
        std::cout << message_json(e).dump() << "\n" << std::flush;
        continue;
      }
      if (terminal_display) std::printf("\r\033[K");
      if (e.has_state()) {
        std::printf("job %s %s%s%s\n", job_id.c_str(), state_word(e.state().state()),
                    e.state().message().empty() ? "" : ": ", e.state().message().c_str());
      } else if (e.has_progress()) {
        const auto& p = e.progress();
        if (terminal_display) {
          const double f = p.phase() == "settling"
                               ? p.phase_time_s() / std::max(1e-9, p.phase_time_limit_s())
                               : double(p.blocks_measured()) / std::max(1, p.blocks_wanted());
          char line[192];
          std::snprintf(
              line, sizeof line, "%-11s %s", p.phase().c_str(),
              discharge_progress_text(p.phase_time_s(), p.blocks_measured(), p.blocks_wanted(),
                                      p.current_rate_beads_per_s(), p.beads_above_exit())
                  .c_str());
          redraw_live_line(
              stdout,
              progress_bar(static_cast<int>(std::clamp(f, 0.0, 1.0) * kProgressBarWidth + 0.5)) +
                  " " + line);
        } else {
          std::printf("progress %s t = %.3f s, %lld beads above exit, %d/%d blocks\n",
                      p.phase().c_str(), p.phase_time_s(),
                      static_cast<long long>(p.beads_above_exit()), p.blocks_measured(),
                      p.blocks_wanted());
        }
      } else if (e.has_block()) {
        std::printf("block %d: Q = %.0f beads/s (t = %.3f .. %.3f s)\n", e.block().index(),
                    e.block().rate_beads_per_s(), e.block().t_start_s(), e.block().t_end_s());
      } else if (e.has_profile()) {
        const auto& p = e.profile();
        const int mid = p.phi_size() / 2;
        if (p.phi_size() > 0) {
          std::printf(
              "profile: %lld crossings, %d frames; at the centre phi = %.3f, v_z = %.1f cm/s\n",
              static_cast<long long>(p.crossings()), p.frames(), p.phi(mid), p.vz_cm_s(mid));
        }
      } else if (e.has_result()) {
        const auto& r = e.result().summary();
        std::printf("result: run %lld, %s, Q = %.0f +- %.0f beads/s over %d blocks\n",
                    static_cast<long long>(r.run_id()), r.state().c_str(),
                    r.flow_rate_mean_beads_per_s(), r.flow_rate_std_beads_per_s(),
                    r.blocks_measured());
      }
      std::fflush(stdout);
    }
    const auto status = reader->Finish();
    if (status.ok() || storage::is_terminal(last)) {
      return last == v1::JOB_STATE_SUCCEEDED ? 0 : 1;
    }
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE || attempt >= 30) {
      return remote.report("watch", status);
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
}

int jobs_command(Remote& remote, const std::string& state, bool mine, bool json) {
  v1::ListJobsRequest req;
  if (!state.empty()) {
    const v1::JobState s = storage::job_state_from_name(state);
    if (s == v1::JOB_STATE_UNSPECIFIED) {
      throw UsageError("--state: '" + state +
                       "' is not a job state (queued, leased, running, succeeded, failed, "
                       "cancelled, clogged)");
    }
    req.set_state(s);
  }
  // The server knows whose token this is; $USER may be a shared account's.
  req.set_mine(mine);
  nlohmann::json out = nlohmann::json::array();
  const auto status = for_each_job(remote, req, [&](const v1::Job& j) {
    if (json) {
      out.push_back({{"job_id", j.job_id()},
                     {"state", state_word(j.state())},
                     {"owner", j.owner()},
                     {"label", j.label()},
                     {"run_id", j.run_id()},
                     {"sweep_id", j.sweep_id()},
                     {"orifice_radius_cm", j.spec().orifice_radius_cm()},
                     {"hopper_angle_deg", j.spec().hopper_angle_deg()},
                     {"attempts", j.attempts()},
                     {"checkpoint_sim_time_s", j.checkpoint_sim_time_s()},
                     {"message", j.message()}});
      return;
    }
    // A job that has checkpointed says how far it could resume from.
    char saved[48] = "";
    if (j.checkpoint_step() > 0 && !storage::is_terminal(j.state())) {
      std::snprintf(saved, sizeof saved, "  [checkpoint at t = %.3f s]", j.checkpoint_sim_time_s());
    }
    // A label is the user's own words: quoted, so that it cannot pass for a column.
    const std::string label = j.label().empty() ? "" : "\"" + j.label() + "\"  ";
    std::printf("%6s %-10s %-10s %sR = %.3g cm  beta = %g deg  %s%s\n", j.job_id().c_str(),
                state_word(j.state()), j.owner().c_str(), label.c_str(),
                j.spec().orifice_radius_cm(), j.spec().hopper_angle_deg(), j.message().c_str(),
                saved);
  });
  if (!status.ok()) return remote.report("jobs", status);
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}

int cancel_command(Remote& remote, const std::vector<std::string>& ids) {
  int rc = 0;
  for (const auto& id : ids) {
    grpc::ClientContext ctx;
    remote.authorize(ctx);
    v1::JobRef ref;
    ref.set_job_id(id);
    v1::Job job;
    const auto status = remote.stub().Cancel(&ctx, ref, &job);
    if (!status.ok()) {
      rc = std::max(rc, remote.report("cancel", status));
      continue;
    }
    std::printf("job %s %s\n", id.c_str(), state_word(job.state()));
  }
  return rc;
}

}  // namespace siloflow::cli
