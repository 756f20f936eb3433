// The one place MonitorState lives while a Monitor runs (docs/monitor.md §3): the feed applies
// messages to it under the hub's lock and the updates they yield go into a bounded ring; each event
// stream starts from a snapshot and then reads the ring from its own cursor. A stream that falls
// more than the ring behind gets a fresh snapshot instead, so a slow browser never holds the feed.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

#include "heave/monitor/monitor_state.hpp"

namespace heave::monitor::detail {

class UpdateHub {
 public:
  static constexpr std::size_t kRingUpdates = 4096;

  explicit UpdateHub(MonitorState& state) : state_(state) {}

  // Feed side: `f(MonitorState&)` returns the updates to queue.
  template <class F>
  void apply(F&& f) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (Update& u : f(state_)) {
        ring_.push_back(std::move(u));
        ++next_seq_;
      }
      while (ring_.size() > kRingUpdates) ring_.pop_front();
    }
    cv_.notify_all();
  }

  struct Batch {
    std::vector<Update> updates;
    std::uint64_t cursor = 0;  // give it to the next call
    bool closed = false;
  };
  // A new stream: the snapshot, and the cursor after it.
  Batch start();
  // Waits up to `timeout` for updates after `cursor`; empty on timeout.
  Batch next(std::uint64_t cursor, std::chrono::milliseconds timeout);
  Update snapshot();
  MonitorCounts counts();
  void close();  // every waiting stream returns closed

 private:
  MonitorState& state_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Update> ring_;
  std::uint64_t next_seq_ = 0;  // seq of the next update; ring_ holds [next_seq_ - size, next_seq_)
  bool closed_ = false;
};

}  // namespace heave::monitor::detail
