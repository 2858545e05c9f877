#include "client/progress_display.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <string>

namespace siloflow::cli {

std::string progress_bar(int filled) {
  filled = std::clamp(filled, 0, kProgressBarWidth);
  return "[" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(kProgressBarWidth - filled), '.') + "]";
}

std::string discharge_progress_text(double phase_time_s, int blocks_measured, int blocks_wanted,
                                    double rate_beads_per_s, long long beads_above_exit) {
  char text[160];
  std::snprintf(text, sizeof text,
                "t = %6.3f s  blocks %d/%d  Q = %.0f beads/s  %lld beads above exit", phase_time_s,
                blocks_measured, blocks_wanted, rate_beads_per_s, beads_above_exit);
  return text;
}

void redraw_live_line(std::FILE* terminal, const std::string& text) {
  winsize size{};
  const int columns =
      ioctl(fileno(terminal), TIOCGWINSZ, &size) == 0 && size.ws_col > 0 ? size.ws_col : 80;
  std::size_t end = 0;
  for (int shown = 0; end < text.size(); ++end) {
    const bool starts_a_character = (static_cast<unsigned char>(text[end]) & 0xC0) != 0x80;
    if (starts_a_character && ++shown > columns - 1) break;
  }
  std::fprintf(terminal, "\r\033[K%s", text.substr(0, end).c_str());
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
    std::snprintf(line, sizeof line, "discharging  %s",
                  discharge_progress_text(p.phase_time_s, p.blocks_measured, p.blocks_wanted,
                                          p.current_rate_beads_per_s, p.beads_above_exit)
                      .c_str());
  }
  if (terminal_) {
    // A bar of the phase's progress: measured blocks while discharging, time while settling.
    const double f = p.phase == protocol::Phase::kSettling
                         ? fraction
                         : static_cast<double>(p.blocks_measured) / p.blocks_wanted;
    const std::string bar = progress_bar(static_cast<int>(f * kProgressBarWidth + 0.5));
    redraw_live_line(out_, bar + " " + line);
    line_open_ = true;
  } else {
    std::fprintf(out_, "%s\n", line);
  }
  std::fflush(out_);
}

}  // namespace siloflow::cli
