#include "client/progress_display.h"

#include <unistd.h>

#include <algorithm>
#include <string>

namespace siloflow::cli {

std::string progress_bar(int filled) {
  filled = std::clamp(filled, 0, kProgressBarWidth);
  return "[" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(kProgressBarWidth - filled), '.') + "]";
}

ProgressDisplay::ProgressDisplay(std::FILE* out, bool enabled)
    : out_(out), enabled_(enabled), terminal_(isatty(fileno(out)) != 0) {}

ProgressDisplay::~ProgressDisplay() {
  finish();
}

void ProgressDisplay::finish() {
  if (line_open_) std::fputc('\n', out_);
  line_open_ = false;
  std::fflush(out_);
}

void ProgressDisplay::on_progress(const protocol::Progress& p) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const auto every = terminal_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
  if (now - last_ < every) return;
  last_ = now;
  const double fraction = std::clamp(p.phase_time_s / p.phase_time_limit_s, 0.0, 1.0);
  char line[256];
  if (p.phase == protocol::Phase::kSettling) {
    std::snprintf(line, sizeof line, "settling     t = %6.3f s  KE = %.2e erg/bead", p.phase_time_s,
                  p.kinetic_energy_per_bead_erg);
  } else {
    std::snprintf(line, sizeof line,
                  "discharging  t = %6.3f s  beads above exit %7lld  blocks %3d/%-3d  Q = %6.0f "
                  "beads/s",
                  p.phase_time_s, static_cast<long long>(p.beads_above_exit), p.blocks_measured,
                  p.blocks_wanted, p.current_rate_beads_per_s);
  }
  if (terminal_) {
    // A bar of the phase's progress: measured blocks while discharging, time while settling.
    const double f = p.phase == protocol::Phase::kSettling
                         ? fraction
                         : static_cast<double>(p.blocks_measured) / p.blocks_wanted;
    const std::string bar = progress_bar(static_cast<int>(f * kProgressBarWidth + 0.5));
    std::fprintf(out_, "\r\033[K%s %s", bar.c_str(), line);
    line_open_ = true;
  } else {
    std::fprintf(out_, "%s\n", line);
  }
  std::fflush(out_);
}

}  // namespace siloflow::cli
