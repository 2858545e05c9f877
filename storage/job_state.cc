#include "storage/job_state.h"

#include <utility>

namespace siloflow::storage {
namespace {

constexpr std::pair<JobState, const char*> kNames[] = {
    {v1::JOB_STATE_QUEUED, "queued"},   {v1::JOB_STATE_LEASED, "leased"},
    {v1::JOB_STATE_RUNNING, "running"}, {v1::JOB_STATE_SUCCEEDED, "succeeded"},
    {v1::JOB_STATE_FAILED, "failed"},   {v1::JOB_STATE_CANCELLED, "cancelled"},
    {v1::JOB_STATE_CLOGGED, "clogged"},
};

}  // namespace

bool is_terminal(JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_CLOGGED || s == v1::JOB_STATE_FAILED ||
         s == v1::JOB_STATE_CANCELLED;
}

bool is_active(JobState s) {
  return s == v1::JOB_STATE_LEASED || s == v1::JOB_STATE_RUNNING;
}

bool can_transition(JobState from, JobState to) {
  if (is_terminal(from) || from == v1::JOB_STATE_UNSPECIFIED) return false;
  if (to == v1::JOB_STATE_CANCELLED) return true;
  switch (from) {
    case v1::JOB_STATE_QUEUED:
      return to == v1::JOB_STATE_LEASED;
    case v1::JOB_STATE_LEASED:
    case v1::JOB_STATE_RUNNING:
      return (from == v1::JOB_STATE_LEASED && to == v1::JOB_STATE_RUNNING) ||
             to == v1::JOB_STATE_QUEUED || to == v1::JOB_STATE_SUCCEEDED ||
             to == v1::JOB_STATE_CLOGGED || to == v1::JOB_STATE_FAILED;
    default:
      return false;
  }
}

const char* job_state_name(JobState state) {
  for (const auto& [s, name] : kNames) {
    if (s == state) return name;
  }
  return "";
}

JobState job_state_from_name(std::string_view name) {
  for (const auto& [s, n] : kNames) {
    if (name == n) return s;
  }
  return v1::JOB_STATE_UNSPECIFIED;
}

std::string sql_name(JobState state) {
  return std::string("'") + job_state_name(state) + "'";
}

std::string sql_list(std::initializer_list<JobState> states) {
  std::string out;
  for (JobState s : states) out += (out.empty() ? "(" : ", ") + sql_name(s);
  return out + ")";
}

JobState job_state_of_run(std::string_view ended_by) {
  return ended_by == "clogged" ? v1::JOB_STATE_CLOGGED : v1::JOB_STATE_SUCCEEDED;
}

}  // namespace siloflow::storage
