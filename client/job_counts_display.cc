#include "client/job_counts_display.h"

#include <unistd.h>

#include "client/progress_display.h"
#include "storage/job_state.h"

namespace siloflow::cli {

void JobCounts::add(v1::JobState state) {
  ++total;
  done += storage::is_terminal(state);
  unsuccessful += storage::is_terminal(state) && state != v1::JOB_STATE_SUCCEEDED;
  running += storage::is_active(state);
  queued += state == v1::JOB_STATE_QUEUED;
}

JobCountsDisplay::JobCountsDisplay(std::FILE* out, std::string what, bool json, nlohmann::json tag)
    : out_(out),
      what_(std::move(what)),
      tag_(std::move(tag)),
      json_(json),
      terminal_(!json && isatty(fileno(out))) {}

JobCountsDisplay::~JobCountsDisplay() {
  if (line_open_) std::fputc('\n', out_);
  std::fflush(out_);
}

void JobCountsDisplay::show(const JobCounts& c) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%s: %d/%d done (%d failed/cancelled/clogged), %d running, %d queued",
                what_.c_str(), c.done, c.total, c.unsuccessful, c.running, c.queued);
  if (line == last_) return;
  last_ = line;
  if (json_) {
    nlohmann::json j = tag_;
    j.update({{"jobs", c.total},
              {"done", c.done},
              {"running", c.running},
              {"queued", c.queued},
              {"failed_cancelled_clogged", c.unsuccessful}});
    std::fprintf(out_, "%s\n", j.dump().c_str());
  } else if (terminal_) {
    const std::string bar = progress_bar(c.total > 0 ? kProgressBarWidth * c.done / c.total : 0);
    redraw_live_line(out_, bar + " " + line);
    line_open_ = true;
  } else {
    std::fprintf(out_, "%s\n", line);
  }
  std::fflush(out_);
}

}  // namespace siloflow::cli
