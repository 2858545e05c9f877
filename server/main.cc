// siloflowd: the lab's server. Clients submit and watch jobs and query runs; workers lease jobs
// and upload results; everything lives in one SQLite file.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "proto/message_limits.h"
#include "server/file_contents.h"
#include "server/service.h"
#include "server/web_view.h"

namespace {

struct Options {
  std::string listen = "127.0.0.1:7421";
  std::string db, tokens, config, tls_cert, tls_key;
  std::string http;  // the web view's HOST:PORT; empty: off
  int local_workers = 0;
  int worker_threads = 1;
  bool insecure = false;  // plain text on an address other hosts reach: the operator said so
  siloflow::server::ServiceConfig service;
};

// Values from the TOML config file; command-line flags given explicitly win.
void apply_config(Options& o, const CLI::App& app) {
  if (o.config.empty()) return;
  const toml::table t = toml::parse_file(o.config);
  auto take = [&](const char* key, const char* flag, auto& target) {
    using T = std::decay_t<decltype(target)>;
    if (app.count(flag) > 0) return;
    if (auto v = t[key].value<T>()) target = *v;
  };
  take("listen", "--listen", o.listen);
  take("db", "--db", o.db);
  take("tokens", "--tokens", o.tokens);
  take("local_workers", "--local-workers", o.local_workers);
  take("tls_cert", "--tls-cert", o.tls_cert);
  take("tls_key", "--tls-key", o.tls_key);
  take("lease_grace_ms", "--lease-grace-ms", o.service.lease_grace_ms);
  take("sync_interval_ms", "--sync-interval-ms", o.service.sync_interval_ms);
  take("max_attempts", "--max-attempts", o.service.max_attempts);
  take("max_queued_per_owner", "--max-queued", o.service.max_queued_per_owner);
  take("restart_grace_ms", "--restart-grace-ms", o.service.restart_grace_ms);
  take("insecure", "--insecure", o.insecure);
  take("http", "--http", o.http);
}

// 127.0.0.0/8, ::1, localhost and a Unix socket (unix:PATH, its file's permissions decide who):
// only this host can connect.
bool is_loopback(const std::string& listen) {
  if (listen.rfind("unix:", 0) == 0) return true;
  const std::string host = listen.substr(0, listen.rfind(':'));
  return host == "localhost" || host == "[::1]" || host == "::1" || host.rfind("127.", 0) == 0;
}

// Tokens cross the network in the clear without TLS: refused unless the operator says so.
void check_transport(const Options& o, const char* flag, const std::string& listen) {
  if (!o.tls_cert.empty() || is_loopback(listen)) return;
  if (!o.insecure) {
    throw std::runtime_error(
        std::string(flag) + " " + listen +
        " is reachable from other hosts, and without TLS every token crosses the network in "
        "plain text; give --tls-cert and --tls-key, or --insecure (insecure = true in the "
        "config) on a network you trust");
  }
  spdlog::warn(
      "listening on {} WITHOUT TLS (--insecure): tokens and results cross the network "
      "in plain text",
      listen);
}

// Local workers are ordinary siloflow-worker processes: beside this binary once installed, in the
// build tree's worker/ folder before. Under TLS they trust the server's own certificate.
std::vector<pid_t> start_local_workers(const Options& o, const std::string& address,
                                       const std::string& self, const std::string& worker_token) {
  std::vector<pid_t> pids;
  const std::filesystem::path here = std::filesystem::path(self).parent_path();
  std::string exe = (here / "siloflow-worker").string();
  if (!std::filesystem::exists(exe)) {
    exe = (here.parent_path() / "worker" / "siloflow-worker").string();
  }
  std::vector<std::string> args = {exe, "--server", address, "--threads",
                                   std::to_string(o.worker_threads)};
  if (!o.tls_cert.empty()) args.insert(args.end(), {"--tls-ca", o.tls_cert});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (int i = 0; i < o.local_workers; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      // siloflowd blocks SIGTERM to sigwait for it; the worker must receive it again.
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      setenv("SILOFLOW_TOKEN", worker_token.c_str(), 1);
      execv(exe.c_str(), argv.data());
      std::fprintf(stderr, "siloflowd: cannot start %s: %s\n", exe.c_str(), std::strerror(errno));
      _exit(127);
    }
    pids.push_back(pid);
  }
  return pids;
}

// The web view when --http is given (null otherwise); throws when it cannot listen.
std::unique_ptr<siloflow::server::WebView> start_web_view(const Options& o,
                                                          siloflow::server::SiloflowState& state) {
  if (o.http.empty()) return nullptr;
  siloflow::server::WebViewConfig view;
  view.listen = o.http, view.tls_cert = o.tls_cert, view.tls_key = o.tls_key;
  auto web = std::make_unique<siloflow::server::WebView>(state, view);
  spdlog::info("web view on {}://{}:{}/", o.tls_cert.empty() ? "http" : "https",
               o.http.substr(0, o.http.rfind(':')), web->port());
  return web;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"siloflowd: the siloflow server (job queue, workers' leases, run store)"};
  app.add_option("--listen", o.listen, "HOST:PORT to listen on (port 0: any free port)");
  app.add_option("--db", o.db, "The SQLite store")->required();
  app.add_option("--tokens", o.tokens, "Tokens file: TOKEN USER ROLE per line")->required();
  app.add_option("--config", o.config, "TOML config; flags override it");
  app.add_option("--local-workers", o.local_workers, "Start this many workers on this host");
  app.add_option("--worker-threads", o.worker_threads, "Threads of each local worker");
  app.add_option("--tls-cert", o.tls_cert, "PEM certificate: serve TLS (with --tls-key)");
  app.add_option("--tls-key", o.tls_key, "PEM private key");
  app.add_option("--lease-grace-ms", o.service.lease_grace_ms,
                 "A worker later than its next sync by this loses its lease");
  app.add_option("--sync-interval-ms", o.service.sync_interval_ms, "Workers sync this often");
  app.add_option("--max-attempts", o.service.max_attempts, "Leases before a job fails");
  app.add_option("--max-queued", o.service.max_queued_per_owner, "Queued jobs per owner");
  app.add_option("--restart-grace-ms", o.service.restart_grace_ms,
                 "After a restart, leases out get this long to be renewed before they expire");
  app.add_option("--http", o.http,
                 "HOST:PORT of the read-only web view (e.g. 127.0.0.1:7422; off unless given)");
  app.add_flag("--insecure", o.insecure,
               "Serve plain text on an address other hosts reach (without TLS)");
  try {
    app.parse(argc, argv);
    apply_config(o, app);
    check_transport(o, "--listen", o.listen);
    if (!o.http.empty()) check_transport(o, "--http", o.http);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "siloflowd: %s\n", e.what());
    return 2;
  }

  // SIGTERM and SIGINT end the server cleanly: block them here, wait for them on a thread.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  // A file-size limit (ulimit -f, systemd's LimitFSIZE=) then fails a write like a full disk
  // does, with an answer to the caller, instead of killing the server.
  signal(SIGXFSZ, SIG_IGN);

  std::unique_ptr<siloflow::server::SiloflowState> state;
  try {
    state = std::make_unique<siloflow::server::SiloflowState>(
        o.db, siloflow::server::TokenTable::load(o.tokens), o.service);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "siloflowd: %s\n", e.what());
    return 2;
  }
  siloflow::server::ClientService client(*state);
  siloflow::server::WorkerService worker(*state);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (!o.tls_cert.empty() || !o.tls_key.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back(
        {siloflow::server::file_contents(o.tls_key, "the TLS key"),
         siloflow::server::file_contents(o.tls_cert, "the TLS certificate")});
    credentials = grpc::SslServerCredentials(ssl);
  }
  int port = 0;
  builder.AddListeningPort(o.listen, credentials, &port);
  builder.SetMaxReceiveMessageSize(siloflow::wire::kMaxMessageBytes);
  builder.SetMaxSendMessageSize(siloflow::wire::kMaxMessageBytes);
  builder.RegisterService(&client);
  builder.RegisterService(&worker);
  auto server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::fprintf(stderr, "siloflowd: cannot listen on %s\n", o.listen.c_str());
    return 1;
  }
  state->set_health_service(server->GetHealthCheckService());
  std::unique_ptr<siloflow::server::WebView> web;
  try {
    web = start_web_view(o, *state);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "siloflowd: %s\n", e.what());
    server->Shutdown();
    return 1;
  }
  const std::string host = o.listen.substr(0, o.listen.rfind(':'));
  const std::string address = host + ":" + std::to_string(port);
  spdlog::info("siloflowd listening on {} (store {})", address, o.db);

  std::vector<pid_t> workers;
  if (o.local_workers > 0) {
    const auto worker_token = state->tokens().any_token_of(siloflow::server::Role::kWorker);
    if (!worker_token) {
      spdlog::error("--local-workers needs a worker token in {}", o.tokens);
    } else {
      workers = start_local_workers(o, address, argv[0], *worker_token);
      spdlog::info("started {} local worker(s)", workers.size());
    }
  }

  int signal = 0;
  sigwait(&stop_signals, &signal);
  spdlog::info("siloflowd stopping (signal {})", signal);
  for (pid_t pid : workers) kill(pid, SIGTERM);
  web.reset();  // its live streams end first: a browser is told, not left hanging
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  state.reset();  // the store thread finishes its queued writes
  // Workers stop within a second or two (a running job is cancelled); past 10 s they are killed.
  for (pid_t pid : workers) {
    int status = 0;
    for (int i = 0; i < 100 && waitpid(pid, &status, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
  spdlog::info("siloflowd stopped");
  return 0;
}
