// siloflowd's read-only web view (--http): a page for the queue, each job and run, the stored
// runs and the sweep figures, and the JSON under /api/ that the page reads (README, "Web view").
//
// Contract:
// - Same source of truth as the gRPC API: jobs and runs are read on the read pool's read-only
//   connections (server/read_pool.h), the server status on the store's thread, and the live
//   stream (/api/events, Server-Sent Events) from the events the server publishes to its
//   watchers (server/event_hub.h). Nothing here writes the store, and no browser polls it.
// - Auth: every /api/ call but /api/login needs a user's or admin's token, as a bearer header or
//   the HttpOnly, SameSite=Strict cookie /api/login sets; a user sees what the API shows them.
// - Names and units are the CLI's `--json` (client/json_output.h); filters are the CLI's
//   (QueryOptions, the same parser); a bad one is a 400 that names the field.
// - Every request is answered: a store read waits at most kReadTimeout, live streams are
//   bounded in number (503 past it) and end when the server stops.
#pragma once

#include <memory>
#include <string>

#include "server/service.h"

namespace siloflow::server {

struct WebViewConfig {
  std::string listen;             // HOST:PORT (port 0: any free port)
  std::string tls_cert, tls_key;  // both given: HTTPS
  // Chart.js as Debian's libjs-chart.js installs it; served to the page as /static/chart.js.
  std::string chart_js = "/usr/share/javascript/chart.js/chart.min.js";
  int max_streams = 32;  // live streams at once (each holds an HTTP thread)
};

class WebView {
 public:
  // Binds the listener and serves on a thread of its own; throws std::runtime_error when it
  // cannot (the address is taken, the certificate cannot be read, Chart.js is missing).
  WebView(SiloflowState& state, WebViewConfig config);
  ~WebView();  // ends the live streams, stops the listener, joins
  WebView(const WebView&) = delete;
  WebView& operator=(const WebView&) = delete;
  int port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace siloflow::server
