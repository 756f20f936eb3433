#include "heave/rig/io/lcm_link.hpp"

#include <poll.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include "heave/command_t.hpp"
#include "heave/common/clock.hpp"
#include "heave/common/error.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/rig/rig_core.hpp"
#include "heave/trial_t.hpp"

namespace heave::rig::io {
namespace {

using heave::clock::mono_us;
using heave::clock::wall_us;

std::int64_t be64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<std::int64_t>(v);
}
std::int32_t be32(const unsigned char* p) {
  return static_cast<std::int32_t>((std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
                                   (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]));
}
std::string hex(std::int64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// Size and fingerprint checks common to both messages.
Rejection check_envelope(const unsigned char* p, std::size_t size, std::size_t max_bytes, std::size_t min_size,
                         std::int64_t want_hash, const char* type) {
  const std::string t = type;
  if (size > max_bytes)
    return t + ": message of " + std::to_string(size) + " bytes exceeds the limit of " + std::to_string(max_bytes);
  if (size < 8) return t + ": message of " + std::to_string(size) + " bytes is too short for a fingerprint";
  const std::int64_t got = be64(p);
  if (got != want_hash)
    return t + ": fingerprint " + hex(got) + " is not heave." + t + "'s " + hex(want_hash) +
           " (the sender uses another message type or an older/newer .lcm)";
  if (size < min_size)
    return t + ": message of " + std::to_string(size) + " bytes is shorter than the smallest valid one (" +
           std::to_string(min_size) + " bytes)";
  return std::nullopt;
}

// Checks a variable array's count field before lcm decode resizes a vector with it.
Rejection check_count(std::int32_t count, std::size_t room, std::size_t elem, const char* field, const char* type) {
  if (count < 0 || static_cast<std::size_t>(count) * elem > room)
    return std::string(type) + ": " + field + " = " + std::to_string(count) + " does not fit the " +
           std::to_string(room) + " bytes that follow";
  return std::nullopt;
}

}  // namespace

Rejection check_policy_bytes(const void* data, std::size_t size, std::size_t max_bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  constexpr std::size_t kFixed = 8 + 5 * 8 + 4;  // hash, utime..amplitude_m, num_params
  if (auto e = check_envelope(p, size, max_bytes, kFixed + 4, heave::policy_t::getHash(), "policy_t"); e) return e;
  const std::int32_t n = be32(p + 48);
  if (auto e = check_count(n, size - kFixed - 4, 8, "num_params", "policy_t"); e) return e;
  const std::size_t tag_at = kFixed + 8 * static_cast<std::size_t>(n);
  if (auto e = check_count(be32(p + tag_at), size - tag_at - 4, 1, "tag_length", "policy_t"); e) return e;
  return std::nullopt;
}

Rejection check_command_bytes(const void* data, std::size_t size, std::size_t max_bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  constexpr std::size_t kFixed = 8 + 3 * 8 + 1;  // hash, utime, run_id, seq, command
  if (auto e = check_envelope(p, size, max_bytes, kFixed + 4, heave::command_t::getHash(), "command_t"); e) return e;
  return check_count(be32(p + kFixed), size - kFixed - 4, 1, "tag_length", "command_t");
}

namespace {

// Decodes after the checks above; a body that still fails (or leaves trailing bytes) is named.
template <class Msg>
Rejection decode_checked(Msg& msg, const void* data, std::size_t size, const char* type) {
  const int n = msg.decode(data, 0, static_cast<int>(size));  // size <= max_message_bytes here
  if (n < 0) return std::string(type) + ": body truncated or malformed (" + std::to_string(size) + " bytes)";
  if (static_cast<std::size_t>(n) != size)
    return std::string(type) + ": " + std::to_string(size - static_cast<std::size_t>(n)) + " trailing bytes after a " +
           std::to_string(n) + "-byte message";
  return std::nullopt;
}

}  // namespace

LcmLink::LcmLink(RigCore& core, LcmLinkOptions options, StatusDecorator decorate)
    : core_(core), opt_(std::move(options)), decorate_(std::move(decorate)) {
  if (!(opt_.status_rate_hz > 0.0 && opt_.status_rate_hz <= 1000.0))
    throw std::invalid_argument("LCM link: status rate " + std::to_string(opt_.status_rate_hz) +
                                " Hz is outside (0, 1000] Hz");
  if (!opt_.replay_guard.state_file().empty() && !opt_.key)
    throw std::invalid_argument("LCM link: a replay state file (" + opt_.replay_guard.state_file() +
                                ") needs a key: the guard checks signed messages only");
  guard_ = std::move(opt_.replay_guard);  // the link owns it from here (LCM thread only)
  opt_.replay_guard = ReplayGuard();
  raw_batch_.samples.resize(kRawSamplesPerBatch);
  raw_batch_.n = kRawSamplesPerBatch;
  raw_bytes_.resize(static_cast<std::size_t>(raw_batch_.getEncodedSize()));  // the largest batch
  raw_batch_.n = 0;
  lcm_ = std::make_unique<lcm::LCM>(opt_.url);
  if (!lcm_->good())
    throw heave::Error("LCM link: cannot open LCM at \"" + opt_.url + "\" (is the URL well formed, e.g. " +
                       kDefaultLcmUrl + ", and does a multicast route exist: ip route add 224.0.0.0/4 dev lo?)");
  heave::lcm_subscribe<&LcmLink::on_policy>(*lcm_, opt_.policy_channel, this);
  heave::lcm_subscribe<&LcmLink::on_command>(*lcm_, opt_.command_channel, this);
}

LcmLink::~LcmLink() { stop(); }

void LcmLink::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void LcmLink::stop() {
  if (!running_.exchange(false)) return;
  wakeup_.notify();  // out of poll() now, not at the next status
  if (thread_.joinable()) thread_.join();
  publish_pending();
  publish_status();
}

// Blocks until a message arrives, the loop has something to publish, or a status is due: in
// lockstep a thread that woke every millisecond of wall time took the core of one of the two
// processes exchanging the tick's frames (docs/benchmarks.md, "Speed").
void LcmLink::run() {
  const int lcm_fd = lcm_->getFileno();
  if (lcm_fd < 0) std::fprintf(stderr, "heave-rig: LCM gives no descriptor to wait on; polling every 1 ms\n");
  bool poll_failing = false;
  while (running_.load(std::memory_order_relaxed)) {
    if (lcm_fd < 0) {
      service(1);
      continue;
    }
    pollfd fds[2] = {{lcm_fd, POLLIN, 0}, {wakeup_.fd(), POLLIN, 0}};
    const int rc = ::poll(fds, 2, ms_until_status());
    const bool failed = rc < 0 && errno != EINTR;
    if (failed && !poll_failing)
      std::fprintf(stderr, "heave-rig: poll on the LCM link failed: %s; polling every 1 ms\n", std::strerror(errno));
    poll_failing = failed;
    if (rc > 0 && (fds[1].revents & POLLIN) != 0) wakeup_.drain();
    service(failed ? 1 : 0);  // a failing poll must not spin: LCM's own 1 ms wait paces it then
  }
}

int LcmLink::ms_until_status() const {
  if (status_due_) return 0;
  const std::int64_t left_us = next_status_us_ - mono_us();
  return left_us <= 0 ? 0 : static_cast<int>((left_us + 999) / 1000);
}

void LcmLink::service(int timeout_ms) {
  lcm_->handleTimeout(timeout_ms);
  publish_pending();
  // A rejection is reported at once (one status per rejected message, so a flood of bad messages
  // costs the sender as much as the rig); otherwise at the configured rate.
  if (status_due_ || mono_us() >= next_status_us_) {
    status_due_ = false;
    publish_status();
    next_status_us_ = mono_us() + static_cast<std::int64_t>(1e6 / opt_.status_rate_hz);
  }
}

void LcmLink::reject(const std::string& reason, RejectedBy by) {
  status_due_ = true;  // LCM thread only, like the handlers that call this
  std::lock_guard lock(mutex_);
  last_rejection_ = reason;
  link_rejection_newest_ = by != RejectedBy::Core;
  if (by == RejectedBy::Decoding) ++counters_.malformed;
}

Rejection LcmLink::authenticate(const heave::policy_t& msg) {
  if (!opt_.key) return std::nullopt;
  Rejection why = heave::auth::check_tag(msg, *opt_.key);
  std::lock_guard lock(mutex_);
  if (why) {
    ++counters_.unauthenticated;
    return why;
  }
  why = guard_.check_policy(msg.run_id, msg.seq);
  if (why) ++counters_.replayed;
  return why;
}

Rejection LcmLink::authenticate(const heave::command_t& msg) {
  if (!opt_.key) return std::nullopt;
  Rejection why = heave::auth::check_tag(msg, *opt_.key);
  std::lock_guard lock(mutex_);
  if (why) {
    ++counters_.unauthenticated;
    return why;
  }
  why = guard_.check_command(msg.seq);
  if (why) ++counters_.replayed;
  return why;
}

void LcmLink::on_policy(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  receive_policy(rbuf->data, rbuf->data_size);
}

void LcmLink::on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  receive_command(rbuf->data, rbuf->data_size);
}

LinkDecision LcmLink::refuse(std::string reason, RejectedBy by, bool policy) {
  {
    std::lock_guard lock(mutex_);
    ++(policy ? counters_.policies_rejected : counters_.commands_rejected);
  }
  reject(reason, by);
  return LinkDecision{false, std::move(reason)};
}

// A failed rewrite of the guard's file does not stop the rig (the guard in memory still holds); it
// is counted and printed once per failing streak, so a full disk shows without flooding the journal.
void LcmLink::note_accepted(bool guard_saved) {
  std::lock_guard lock(mutex_);
  link_rejection_newest_ = false;
  if (!guard_saved) {
    ++counters_.replay_state_save_failures;
    if (!guard_save_failing_)
      std::fprintf(stderr, "heave-rig: replay state not saved: %s (the guard holds in memory)\n",
                   guard_.save_error().c_str());
  }
  guard_save_failing_ = !guard_saved;
}

LinkDecision LcmLink::receive_policy(const void* data, std::size_t size) {
  {
    std::lock_guard lock(mutex_);
    ++counters_.policies_received;
  }
  heave::policy_t msg;
  Rejection why = check_policy_bytes(data, size, opt_.max_message_bytes);
  if (!why) why = decode_checked(msg, data, size, "policy_t");
  if (why) return refuse("HEAVE_POLICY rejected: " + *why, RejectedBy::Decoding, true);
  if (auto bad = authenticate(msg))
    return refuse("HEAVE_POLICY seq " + std::to_string(msg.seq) + " rejected: " + *bad, RejectedBy::Authentication,
                  true);
  const PolicyDecision d = core_.submit_policy(msg);
  if (!d.accepted) return refuse("policy seq " + std::to_string(msg.seq) + " " + d.summary(), RejectedBy::Core, true);
  note_accepted(guard_.accept_policy(msg.run_id, msg.seq));
  return LinkDecision{true, ""};
}

LinkDecision LcmLink::receive_command(const void* data, std::size_t size) {
  {
    std::lock_guard lock(mutex_);
    ++counters_.commands_received;
  }
  heave::command_t msg;
  Rejection why = check_command_bytes(data, size, opt_.max_message_bytes);
  if (!why) why = decode_checked(msg, data, size, "command_t");
  if (why) return refuse("HEAVE_COMMAND rejected: " + *why, RejectedBy::Decoding, false);
  if (auto bad = authenticate(msg))
    return refuse("HEAVE_COMMAND seq " + std::to_string(msg.seq) + " rejected: " + *bad, RejectedBy::Authentication,
                  false);
  const CommandDecision d = core_.submit_command(msg);
  if (!d.accepted)
    return refuse("command seq " + std::to_string(msg.seq) + " rejected: " + d.reason, RejectedBy::Core, false);
  const bool names_run = msg.command == heave::command_t::CENTER || msg.command == heave::command_t::START;
  note_accepted(guard_.accept_command(msg.seq, msg.run_id, names_run));
  return LinkDecision{true, ""};
}

// Drains both queues on every pass (docs/design.md §4.3). Raw samples are popped straight into the
// batch's slots and sent kRawSamplesPerBatch at a time, oldest first; what is left at the end goes
// out as a partial batch, so a sample waits at most until the next pass, never for a full batch.
void LcmLink::publish_pending() {
  heave::trial_t trial;
  std::uint64_t trials = 0;
  while (core_.pop_trial(trial)) {
    lcm_->publish(opt_.trial_channel, &trial);
    ++trials;
  }
  {
    std::lock_guard lock(mutex_);
    counters_.trials_published += trials;
  }
  raw_batch_.n = 0;
  while (core_.pop_raw(raw_batch_.samples[static_cast<std::size_t>(raw_batch_.n)])) {
    if (!opt_.publish_raw) continue;  // always drained so the queue never fills; sent on request
    if (++raw_batch_.n == kRawSamplesPerBatch) publish_raw_batch();
  }
  if (raw_batch_.n > 0) publish_raw_batch();
}

void LcmLink::publish_raw_batch() {
  raw_batch_.utime = wall_us();
  const int size = raw_batch_.getEncodedSize();
  raw_batch_.encode(raw_bytes_.data(), 0, size);  // size <= raw_bytes_.size(): n <= kRawSamplesPerBatch
  lcm_->publish(opt_.raw_channel, raw_bytes_.data(), static_cast<unsigned>(size));
  {
    std::lock_guard lock(mutex_);
    counters_.raw_published += static_cast<std::uint64_t>(raw_batch_.n);
    ++counters_.raw_batches_published;
  }
  raw_batch_.n = 0;
}

void LcmLink::publish_status() {
  heave::status_t st = core_.status_snapshot();
  st.utime = wall_us();
  if (decorate_) decorate_(st);
  {
    std::lock_guard lock(mutex_);
    if (link_rejection_newest_) st.rejection = last_rejection_;  // the core never saw that message
    ++counters_.status_published;
  }
  lcm_->publish(opt_.status_channel, &st);
}

LcmLinkCounters LcmLink::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::string LcmLink::last_rejection() const {
  std::lock_guard lock(mutex_);
  return last_rejection_;
}

}  // namespace heave::rig::io
