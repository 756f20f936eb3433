#include "update_hub.hpp"

namespace heave::monitor::detail {

UpdateHub::Batch UpdateHub::start() {
  const std::lock_guard<std::mutex> lock(mutex_);
  Batch b;
  b.updates.push_back(state_.snapshot());
  b.cursor = next_seq_;
  b.closed = closed_;
  return b;
}

UpdateHub::Batch UpdateHub::next(std::uint64_t cursor, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return closed_ || next_seq_ > cursor; });
  Batch b;
  b.closed = closed_;
  b.cursor = next_seq_;
  const std::uint64_t oldest = next_seq_ - ring_.size();
  if (cursor < oldest) {  // fell behind the ring: start over from the whole state
    b.updates.push_back(state_.snapshot());
    return b;
  }
  for (std::uint64_t s = cursor; s < next_seq_; ++s) b.updates.push_back(ring_[s - oldest]);
  return b;
}

Update UpdateHub::snapshot() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return state_.snapshot();
}

MonitorCounts UpdateHub::counts() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return state_.counts();
}

void UpdateHub::close() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

}  // namespace heave::monitor::detail
