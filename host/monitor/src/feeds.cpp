#include "feeds.hpp"

#include <chrono>
#include <cstdio>
#include <exception>

#include "heave/common/clock.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/raw_batch_t.hpp"

namespace heave::monitor::detail {
namespace {

constexpr int kLcmWaitMs = 100;                     // how soon the LCM thread sees stop()
constexpr std::chrono::milliseconds kLogPoll{250};  // how often a followed log is reread
// HEAVE_RAW carries 1 kHz of samples (in lockstep in bursts many times that), 16 to a datagram: the
// kernel's default socket buffer (~200 KB) holds about a second of it, too little for a lockstep
// burst while the page is being served. 2 MB holds many; the kernel caps it at net.core.rmem_max.
constexpr const char* kRecvBuffer = "recv_buf_size=2097152";

// The URL with a larger receive buffer for udpm, unless it names one itself.
std::string with_receive_buffer(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0 || url.find("recv_buf_size") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") + kRecvBuffer;
}

// lcm-gen's decoders throw on a negative array count: a crafted message is ignored, not fatal.
template <class M>
bool decode(M& m, const void* data, int size) {
  try {
    return m.decode(data, 0, size) == size;
  } catch (const std::exception&) {
    return false;
  }
}

template <class M, class F>
bool apply_as(UpdateHub& hub, const void* data, int size, F&& on) {
  M m;
  if (!decode(m, data, size)) return false;
  hub.apply([&](MonitorState& s) { return on(s, m); });
  return true;
}

}  // namespace

bool apply_message(UpdateHub& hub, const Channels& ch, const std::string& channel, const void* data, int size,
                   std::int64_t at_us) {
  if (channel == ch.trial)
    return apply_as<heave::trial_t>(hub, data, size,
                                    [&](MonitorState& s, const auto& m) { return s.on_trial(m, at_us); });
  if (channel == ch.status)
    return apply_as<heave::status_t>(hub, data, size,
                                     [&](MonitorState& s, const auto& m) { return s.on_status(m, at_us); });
  if (channel == ch.policy)
    return apply_as<heave::policy_t>(hub, data, size,
                                     [&](MonitorState& s, const auto& m) { return s.on_policy(m, at_us); });
  if (channel == ch.raw)
    return apply_as<heave::raw_batch_t>(hub, data, size,
                                        [&](MonitorState& s, const auto& m) { return s.on_raw(m, at_us); });
  return true;  // another channel (a log's commands): not shown
}

LcmFeed::LcmFeed(UpdateHub& hub, const std::string& url, const Channels& channels)
    : hub_(hub), channels_(channels), lcm_(with_receive_buffer(url)) {
  if (!lcm_.good())
    throw MonitorError("cannot open LCM at '" + url +
                       "' (expected e.g. udpm://239.255.76.67:7667?ttl=0; a udpm URL needs a multicast route)");
  for (const std::string* c : {&channels_.trial, &channels_.status, &channels_.policy, &channels_.raw})
    heave::lcm_subscribe<&LcmFeed::on_message>(lcm_, *c, this);
  thread_ = std::thread([this] { run(); });
}

LcmFeed::~LcmFeed() { stop(); }

void LcmFeed::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void LcmFeed::on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) {
  (void)apply_message(hub_, channels_, channel, rb->data, static_cast<int>(rb->data_size), heave::clock::wall_us());
}

void LcmFeed::run() {
  while (!stop_.load()) {
    if (lcm_.handleTimeout(kLcmWaitMs) < 0) {
      std::fprintf(stderr, "heave monitor: LCM receive failed; the page stops updating\n");
      return;
    }
  }
}

LogFeed::LogFeed(UpdateHub& hub, std::filesystem::path log_path, const Channels& channels)
    : hub_(hub), path_(std::move(log_path)), channels_(channels) {
  if (!std::filesystem::exists(path_))
    throw MonitorError(path_.string() + ": no event log (a run directory of heave learn or heave demo has one)");
  thread_ = std::thread([this] { run(); });
}

LogFeed::~LogFeed() { stop(); }

void LogFeed::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void LogFeed::run() {
  lcm::LogFile log(path_.string(), "r");
  if (!log.good()) {
    std::fprintf(stderr, "heave monitor: cannot read %s\n", path_.c_str());
    return;
  }
  std::FILE* f = log.getFilePtr();
  long good_end = 0;
  while (!stop_.load()) {
    const lcm::LogEvent* e = log.readNextEvent();
    if (e != nullptr) {
      good_end = std::ftell(f);
      (void)apply_message(hub_, channels_, e->channel, e->data, e->datalen, e->timestamp);
      continue;
    }
    // At the end, or a record still being written: back to the last whole one and look again.
    std::fseek(f, good_end, SEEK_SET);
    std::this_thread::sleep_for(kLogPoll);
  }
}

}  // namespace heave::monitor::detail
