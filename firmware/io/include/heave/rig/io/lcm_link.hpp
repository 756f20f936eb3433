// LcmLink: heave-rig's side of the host link (docs/design.md §3.3), on its own thread.
// Subscribes HEAVE_POLICY and HEAVE_COMMAND and decodes the raw bytes itself, so a message with a
// wrong fingerprint, random bytes, a truncated body or an oversized payload is rejected with a
// reason that shows in HEAVE_STATUS (never dropped silently). Decoded messages go to
// RigCore::submit_policy / submit_command; trials (RigCore::pop_trial) are published on HEAVE_TRIAL
// as soon as the tick produces them, HEAVE_STATUS at the configured rate and at once after a
// rejection (so the sender learns why within one LCM pass), optionally HEAVE_RAW: the tick's samples
// in raw_batch_t of at most kRawSamplesPerBatch, oldest first, a partial one ending each drain.
// The thread blocks in poll() on LCM's descriptor and on wakeup(), which the control loop
// signals when a trial is finished or the raw-sample queue fills (ControlLoop::set_link_wakeup);
// otherwise it wakes only when the next status is due.
// The hand-offs with the tick are RigCore's lock-free queues; this thread never touches the bus.
//
// Signed messages (docs/hardening.md): with LcmLinkOptions::key set, every HEAVE_POLICY and
// HEAVE_COMMAND (ESTOP included) must carry an HMAC-SHA256 tag under that key, and pass the replay
// guard: a command's seq above the last accepted command's, a policy's seq above the last accepted
// policy's of the same run_id (another run's policy goes on to RigCore, whose run check decides).
// A missing, wrong or replayed tag is rejected here with its reason in HEAVE_STATUS.rejection and
// never reaches the core, so the policy executing keeps running.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "heave/auth/auth.hpp"
#include "heave/command_t.hpp"
#include "heave/common/error.hpp"
#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/rig/io/replay_guard.hpp"
#include "heave/rig/io/wakeup.hpp"
#include "heave/status_t.hpp"

namespace lcm {
class LCM;
class ReceiveBuffer;
}  // namespace lcm

namespace heave::rig {
class RigCore;
}  // namespace heave::rig

namespace heave::rig::io {

inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

// HEAVE_RAW's samples per datagram. One datagram per 1 kHz tick overflowed the receivers' sockets
// (every member of the group, the rig included, receives each one) and lost trials; 16 samples are
// the most that fit one 1,500-byte Ethernet frame with the batch's, LCM's and UDP/IPv4's headers
// (raw_batch_t.lcm; asserted in lcm_link_test), so a lab network never IP-fragments HEAVE_RAW.
inline constexpr int kRawSamplesPerBatch = heave::raw_batch_t::MAX_SAMPLES;

struct LcmLinkOptions {
  std::string url = kDefaultLcmUrl;
  std::string policy_channel = "HEAVE_POLICY";
  std::string command_channel = "HEAVE_COMMAND";
  std::string trial_channel = "HEAVE_TRIAL";
  std::string status_channel = "HEAVE_STATUS";
  std::string raw_channel = "HEAVE_RAW";
  double status_rate_hz = 20.0;          // docs/design.md §3.3: 10-50 Hz
  bool publish_raw = false;              // HEAVE_RAW: every tick's sample, in batches
  std::size_t max_message_bytes = 4096;  // a policy or command is < 200 bytes; more is an attack or a bug
  std::optional<heave::auth::Key> key;   // when set, only signed, fresh policies and commands pass
  // With a key: the replay guard, loaded by the caller (ReplayGuard(path) keeps it in a file, so it
  // survives a restart, and throws on a damaged one before anything opens; default: in memory).
  ReplayGuard replay_guard;
};

// Why one received message was rejected before it reached the core (empty when it decoded).
// Exposed for tests; the link calls these on every message.
Rejection check_policy_bytes(const void* data, std::size_t size, std::size_t max_bytes);
Rejection check_command_bytes(const void* data, std::size_t size, std::size_t max_bytes);

// What the link decided about one received message: accepted by the core, or why not.
struct LinkDecision {
  bool accepted = false;
  std::string reason;  // "" when accepted; otherwise never empty
};

struct LcmLinkCounters {
  std::uint64_t policies_received = 0, policies_rejected = 0;
  std::uint64_t commands_received = 0, commands_rejected = 0;
  std::uint64_t malformed = 0;                   // failed decoding (fingerprint, size, body)
  std::uint64_t unauthenticated = 0;             // missing or wrong tag (key configured)
  std::uint64_t replayed = 0;                    // valid tag but seq not above the last accepted one
  std::uint64_t replay_state_save_failures = 0;  // the guard's state file could not be rewritten
  std::uint64_t trials_published = 0, status_published = 0;
  std::uint64_t raw_published = 0;          // samples sent on HEAVE_RAW
  std::uint64_t raw_batches_published = 0;  // datagrams they took (raw_batch_t)
};

class LcmLink {
 public:
  // Fills the loop's fields of a status message (timing, deadline misses) on the LCM thread.
  using StatusDecorator = std::function<void(heave::status_t&)>;

  // Throws std::runtime_error naming the URL when LCM cannot be initialised, std::invalid_argument
  // for a replay guard with a state file but no key.
  LcmLink(RigCore& core, LcmLinkOptions options, StatusDecorator decorate = {});
  ~LcmLink();  // stops the thread
  LcmLink(const LcmLink&) = delete;
  LcmLink& operator=(const LcmLink&) = delete;

  void start();
  void stop();  // publishes a final status, then joins
  // Signalled by the control loop when there is something to publish (ControlLoop::set_link_wakeup).
  Wakeup& wakeup() noexcept { return wakeup_; }
  // One pass of the thread's work, for tests that drive the link without its thread.
  void service(int timeout_ms);
  // The whole path of one received HEAVE_POLICY / HEAVE_COMMAND payload (decode, tag, replay
  // guard, core admission); the LCM handlers call these, fuzz targets and tests may too (LCM thread).
  LinkDecision receive_policy(const void* data, std::size_t size);
  LinkDecision receive_command(const void* data, std::size_t size);

  LcmLinkCounters counters() const;
  std::string last_rejection() const;  // most recent reason, from decoding or from the core
  const LcmLinkOptions& options() const noexcept { return opt_; }
  // The link's LCM instance: with the in-process provider memq:// a test publishes and subscribes
  // through it to exercise the real decode path without a network.
  lcm::LCM& lcm() noexcept { return *lcm_; }

 private:
  void on_policy(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void publish_pending();
  void publish_raw_batch();  // raw_batch_ as it stands (n > 0); empties it
  void publish_status();
  enum class RejectedBy { Decoding, Authentication, Core };
  void reject(const std::string& reason, RejectedBy by);
  LinkDecision refuse(std::string reason, RejectedBy by, bool policy);  // counts, reports, returns
  void note_accepted(bool guard_saved);  // the core took it; the guard moved (and was saved?)
  // "" when the message may go to the core (no key, or a valid tag and a fresh seq).
  Rejection authenticate(const heave::policy_t& msg);
  Rejection authenticate(const heave::command_t& msg);
  void run();
  int ms_until_status() const;  // poll timeout: 0 when a status is due

  RigCore& core_;
  LcmLinkOptions opt_;
  StatusDecorator decorate_;
  std::unique_ptr<lcm::LCM> lcm_;
  Wakeup wakeup_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::int64_t next_status_us_ = 0;
  bool status_due_ = false;  // a rejection happened: publish its reason now, not at the next period
  // HEAVE_RAW's batch and its encoding (LCM thread only), sized once for kRawSamplesPerBatch: lcm-gen
  // encodes `n` samples whatever samples.size() is, so a batch costs no allocation.
  heave::raw_batch_t raw_batch_;
  std::vector<std::uint8_t> raw_bytes_;

  mutable std::mutex mutex_;  // guards counters_ and the rejection (read by tests/main; never the tick)
  LcmLinkCounters counters_;
  std::string last_rejection_;
  bool link_rejection_newest_ = false;  // the newest rejection was the link's: the core never saw it
  // Replay guard (LCM thread only): the last policy and command the core accepted.
  ReplayGuard guard_;
  bool guard_save_failing_ = false;  // guarded by mutex_: the last rewrite of its file failed
};

}  // namespace heave::rig::io
