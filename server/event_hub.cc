#include "server/event_hub.h"

#include "client/json_output.h"
#include "storage/job_state.h"

namespace siloflow::server {

void EventHub::publish(const v1::JobEvent& event) {
  // A result goes as its row, which is what a list shows (the report, with a paper-scale run's
  // 10^5 crossings, is not even copied).
  v1::JobEvent row_only;
  if (event.has_result()) {
    row_only.set_job_id(event.job_id());
    row_only.set_sequence(event.sequence());
    *row_only.mutable_result()->mutable_summary() = event.result().summary();
  }
  const v1::JobEvent& sent = event.has_result() ? row_only : event;
  nlohmann::ordered_json json = cli::message_json(sent);
  if (sent.has_state()) json["state"]["state"] = storage::job_state_name(sent.state().state());
  const std::int64_t job_id = std::stoll(event.job_id());
  std::lock_guard lock(mutex_);
  if (event.has_progress()) live_[job_id].progress = json["progress"];
  if (event.has_block()) live_[job_id].blocks.push_back(json["block"]);
  // Ended, or back in the queue (a resumed run sends its blocks again): nothing live to keep.
  if (event.has_result() || (event.has_state() && !storage::is_active(event.state().state()))) {
    live_.erase(job_id);
  }
  ring_.push_back(json.dump());
  ++last_;
  if (ring_.size() > capacity_) ring_.pop_front();
  wake_.notify_all();
}

EventHub::Batch EventHub::wait(std::uint64_t after, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  Batch batch;
  if (after > last_) {
    batch.missed = true;
    batch.last = last_;
    return batch;
  }
  wake_.wait_for(lock, timeout, [&] { return closed_ || last_ > after; });
  batch.closed = closed_;
  batch.last = last_;
  const std::uint64_t first = last_ - ring_.size() + 1;  // the number of ring_.front()
  if (after + 1 < first) {
    batch.missed = true;
    after = first - 1;
  }
  for (std::uint64_t n = after + 1; n <= last_; ++n) {
    batch.events.emplace_back(n, ring_[n - first]);
  }
  return batch;
}

std::uint64_t EventHub::last_number() {
  std::lock_guard lock(mutex_);
  return last_;
}

void EventHub::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  wake_.notify_all();
}

nlohmann::ordered_json EventHub::live(std::int64_t job_id) {
  std::lock_guard lock(mutex_);
  const auto it = live_.find(job_id);
  if (it == live_.end()) return nullptr;
  return {{"progress", it->second.progress}, {"blocks", it->second.blocks}};
}

std::map<std::int64_t, nlohmann::ordered_json> EventHub::live_progress() {
  std::lock_guard lock(mutex_);
  std::map<std::int64_t, nlohmann::ordered_json> out;
  for (const auto& [id, l] : live_) out[id] = l.progress;
  return out;
}

}  // namespace siloflow::server
