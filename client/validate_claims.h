// The claims `siloflow validate` checks (docs/validation.md), each with the paper's statement,
// siloflow's tolerance and why, fixed here before any run: a claim that fails is reported, never
// tuned away. Each check reads the runs of the plan's studies and answers with a value (with its
// uncertainty) and a verdict.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "client/validate_plan.h"
#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

enum class Verdict { pass, fail, not_resolved, not_run };
const char* to_string(Verdict v);

struct ClaimResult {
  std::string value;  // siloflow's number(s) with their uncertainty, or why there are none
  Verdict verdict;
  // When not resolved: the points of the claim's study whose runs with another seed would
  // narrow the difference (empty where more seeds are not the remedy).
  std::vector<SweepPoint> to_repeat = {};
};

// The stored runs of each study of the plan, by the study's name.
struct ValidationData {
  std::map<std::string, std::vector<v1::RunResult>> runs;  // seed 1's first, then the repeats
  const std::vector<v1::RunResult>& study(const std::string& name) const;
  // One run per point of a study, its first seed's: what the fits and the figures show. The
  // repeats serve the differences they were run for; a fit in which the radii that happened to
  // be repeated weighed more would depend on earlier verdicts.
  std::vector<v1::RunResult> first_seed(const std::string& name) const;
  // The cross-run fit of a study's first-seed runs (wire/cross_run_analysis.h).
  v1::FitResponse fits(const std::string& name) const;
};

// A stored run's point of a sweep.
SweepPoint axes_of(const v1::RunSummary& summary);

// Whether a group's fit gives the law Eq. 6 to correlate with: γ and φ_∞, over 3 radii or more.
bool law_is_fitted(const v1::FitGroup& group);

struct Claim {
  std::string id;         // "fig5.gamma"
  std::string figure;     // the study whose runs it reads
  std::string paper;      // what the paper says
  std::string tolerance;  // what siloflow must show, and why that tolerance
  std::function<ClaimResult(const ValidationData&)> check;
};

const std::vector<Claim>& validation_claims();

}  // namespace siloflow::cli
