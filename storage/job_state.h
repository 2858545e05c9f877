// A job's state: siloflow.v1.JobState is the one type for it, from the jobs table (which keeps
// its lower-case name) to the CLI and the Python client. The life cycle:
//
//   queued ──lease──▶ leased ──first progress──▶ running ──report──▶ succeeded | clogged
//     ▲                 │                          │      ──failure─▶ failed
//     └─ lost lease ────┴──────────────────────────┘      (too many lost leases: failed)
//   leased | running ──the worker stops and gives the lease back──▶ queued (no attempt spent)
//   any state that is not terminal ──cancel (owner or admin)──▶ cancelled
//
// Terminal states never change again; a job's run is stored in the transaction that ends it.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::storage {

using JobState = v1::JobState;

// succeeded, clogged, failed, cancelled.
bool is_terminal(JobState state);
// leased or running: a worker holds the job.
bool is_active(JobState state);
// Whether the life cycle above has the step from → to.
bool can_transition(JobState from, JobState to);

// "queued", "leased", ...; "" for an unknown state.
const char* job_state_name(JobState state);
// JOB_STATE_UNSPECIFIED for an unknown name.
JobState job_state_from_name(std::string_view name);
// The states as SQL text: "'queued'", and "('leased', 'running')" for a list.
std::string sql_name(JobState state);
std::string sql_list(std::initializer_list<JobState> states);
inline constexpr std::initializer_list<JobState> kActiveStates = {v1::JOB_STATE_LEASED,
                                                                  v1::JOB_STATE_RUNNING};

// How a job ends with its run, from the run report's discharge.ended_by: an arch that stopped the
// flow is a clogged job; a measured, emptied or timed-out discharge a succeeded one (its state
// column says which). A run that ended "cancelled" is not a job's end: its worker stopped, and the
// job goes back to the queue (JobQueue::give_back); only a user's cancel makes a job cancelled.
JobState job_state_of_run(std::string_view ended_by);

}  // namespace siloflow::storage
