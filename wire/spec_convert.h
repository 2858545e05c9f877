// siloflow.v1.JobSpec ⇄ protocol::DischargeSpec. Unset fields of a JobSpec take the engine's
// defaults; a JobSpec made from a DischargeSpec sets every field, so it means the same on any
// server.
#pragma once

#include <vector>
#include "core/protocol/discharge_spec.h"

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::wire {

// What a JobSpec may not say that a DischargeSpec cannot tell apart: a time step or a fill
// height given as 0, negative or NaN (unset means the default; the core reads 0 as "derive it"),
// and threads outside [1, 256]. Then every rule of protocol::validate on the converted spec.
// Empty when the spec is valid.
std::vector<dem::ParameterError> validate(const v1::JobSpec& spec);

protocol::DischargeSpec to_discharge_spec(const v1::JobSpec& spec);

// The most work a job may ask for: its beads (a count, or the lattice sites of a fill height) ×
// the steps of settling and discharge at their time limits. Finite for every spec that validate()
// accepts; a server compares it with its limit.
struct JobCost {
  double beads = 0.0;
  double steps = 0.0;
  double bead_steps() const { return beads * steps; }
};
JobCost job_cost(const v1::JobSpec& valid_spec);

// How many jobs a sweep's Cartesian product makes (an empty list keeps the base value: a factor
// of 1), in floating point, so that it is known before anything is built and no list lengths
// overflow it.
double sweep_size(const v1::SweepRequest& sweep);
// threads = 0 leaves the choice to the worker.
v1::JobSpec to_job_spec(const protocol::DischargeSpec& spec, int threads);

}  // namespace siloflow::wire
