// What feeds a Monitor's hub (docs/monitor.md §3): LcmFeed subscribes on its own lcm::LCM and
// thread; LogFeed reads a run's events.lcmlog to its end at once, then follows it while it grows
// (a running run), rereading a record torn at the tail once it is whole.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "heave/monitor/monitor.hpp"

#include "update_hub.hpp"

namespace heave::monitor::detail {

class Feed {
 public:
  virtual ~Feed() = default;
  virtual void stop() = 0;  // joins the thread; idempotent
};

// Decodes one message of a channel into the state; false when it does not decode (counted, ignored).
bool apply_message(UpdateHub& hub, const Channels& ch, const std::string& channel, const void* data, int size,
                   std::int64_t at_us);

class LcmFeed final : public Feed {
 public:
  LcmFeed(UpdateHub& hub, const std::string& url, const Channels& channels);  // throws MonitorError
  ~LcmFeed() override;
  void stop() override;

 private:
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel);
  void run();
  UpdateHub& hub_;
  Channels channels_;
  lcm::LCM lcm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class LogFeed final : public Feed {
 public:
  LogFeed(UpdateHub& hub, std::filesystem::path log_path, const Channels& channels);  // throws MonitorError
  ~LogFeed() override;
  void stop() override;

 private:
  void run();
  UpdateHub& hub_;
  std::filesystem::path path_;
  Channels channels_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace heave::monitor::detail
