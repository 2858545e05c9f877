// Live progress of an embedded run on stderr: one line redrawn in place on a terminal, a line every
// few seconds otherwise.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "core/protocol/discharge.h"

namespace siloflow::cli {

// "[#####...............]": `filled` of a 20-character bar, the live displays' one bar.
inline constexpr int kProgressBarWidth = 20;
std::string progress_bar(int filled);

// "t = 0.212 s  blocks 17/30  Q = 2435 beads/s  414 beads above exit": a discharge's progress,
// Q before the count of beads so that a line cut to an 80-column terminal still shows it.
std::string discharge_progress_text(double phase_time_s, int blocks_measured, int blocks_wanted,
                                    double rate_beads_per_s, long long beads_above_exit);

// Redraws a terminal's last line in place with `text`, cut to one column less than the terminal's
// width (80 when it says none): a line that wraps is not redrawn by a carriage return but scrolls
// a new line at every update. The cut counts UTF-8 characters, not bytes.
void redraw_live_line(std::FILE* terminal, const std::string& text);

class ProgressDisplay : public protocol::DischargeObserver {
 public:
  ProgressDisplay(std::FILE* out, bool enabled);
  ~ProgressDisplay() override;
  void on_progress(const protocol::Progress& p) override;
  void finish();

 private:
  std::FILE* out_;
  bool enabled_;
  bool terminal_;
  bool line_open_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace siloflow::cli
