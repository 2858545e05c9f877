// What `siloflow validate` runs: the studies behind the paper's figures (docs/validation.md), each
// a small sweep of β, R, ε and μ_w at one scale. A point is a run's options as `siloflow run`
// takes them, so a stored run of the same work (its job key) is reused, and a point the user
// reruns by hand is the same run.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "client/run_options.h"

namespace siloflow::cli {

enum class ValidationScale { tiny, quick, paper };

// "tiny", "quick" or "paper"; throws UsageError for another word.
ValidationScale parse_validation_scale(const std::string& word);
const char* to_string(ValidationScale scale);

// Whether two runs' values of a parameter (β, R, ε, μ_w) are the same point of a sweep: the one
// rule by which the plan, the claims and the report's figures pick runs.
bool same_parameter(double a, double b);

// A point of a sweep by its four axes: how a claim names the runs it reads.
struct SweepPoint {
  double beta_deg = 0, radius_cm = 1, gap_over_d = 1.10, plate_friction = 0.23;
};
bool same_point(const SweepPoint& a, const SweepPoint& b);
bool contains_point(const std::vector<SweepPoint>& points, const SweepPoint& p);
// "β = 30°, R = 1.95 cm, ε = 1.10 d, μ_w = 0.23"
std::string point_label(const SweepPoint& point);

struct ValidationPoint {
  RunOptions options;
  std::string label;  // point_label, and what else tells it from its study's other points
  SweepPoint axes;
};

struct Study {
  std::string name;   // "fig2b": the key of its claims and its figures' files
  std::string title;  // what the paper's figure shows
  std::vector<ValidationPoint> points;
};

struct ValidationPlan {
  ValidationScale scale;
  bool meaningful;   // false for tiny: its verdicts say nothing of the physics
  std::string note;  // how this scale differs from the paper's system
  std::vector<Study> studies;
  // A claim on a small difference that is not resolved has its points run again with seeds
  // 2, 3, ... up to this many seeds in all (docs/validation.md, "Seeds").
  int max_seeds = 3;
};

ValidationPlan validation_plan(ValidationScale scale);

// The points of `study` in `plan` (seed 1) at the axes of `points`, with `seed` instead, their
// labels saying so.
std::vector<ValidationPoint> with_seed(const Study& study, const std::vector<SweepPoint>& points,
                                       std::uint64_t seed);

}  // namespace siloflow::cli
