// How far a set of jobs on the server has come (a sweep, or a validation's points), as a line
// with a bar that is redrawn in place on a terminal, or printed again only when it changes
// otherwise; or as one JSON object per change.
#pragma once

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

struct JobCounts {
  int total = 0, done = 0, unsuccessful = 0, running = 0, queued = 0;
  void add(v1::JobState state);  // one job in this state
};

class JobCountsDisplay {
 public:
  // `what` names the set in the line ("sweep 1a2b", "validation"), `tag` in each JSON object
  // ({"sweep_id": "1a2b"}).
  JobCountsDisplay(std::FILE* out, std::string what, bool json,
                   nlohmann::json tag = nlohmann::json::object());
  ~JobCountsDisplay();  // ends an open line
  JobCountsDisplay(const JobCountsDisplay&) = delete;
  JobCountsDisplay& operator=(const JobCountsDisplay&) = delete;
  void show(const JobCounts& counts);

 private:
  std::FILE* out_;
  std::string what_;
  nlohmann::json tag_;
  bool json_, terminal_;
  bool line_open_ = false;
  std::string last_;
};

}  // namespace siloflow::cli
