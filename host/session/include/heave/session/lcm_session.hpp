// Drives a Session over real LCM (`heave learn`): HEAVE_POLICY / HEAVE_COMMAND out, HEAVE_TRIAL /
// HEAVE_STATUS in, on the channels and URL of the config's [link]. Single-threaded: LCM's
// handlers run inside handleTimeout() on the same thread as the session.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "heave/auth/auth.hpp"
#include "heave/session/link_watch.hpp"
#include "heave/session/session.hpp"

namespace heave::session {

// With a key (link.key_file, docs/hardening.md) every policy and command goes out HMAC-SHA256-signed.
// With a watch, every policy's run and seq are told to it before they go out.
class LcmRigPort final : public RigPort {
 public:
  LcmRigPort(lcm::LCM& lcm, const LinkConfig& link, std::optional<heave::auth::Key> key = std::nullopt,
             LinkWatch* watch = nullptr)
      : lcm_(lcm), link_(link), key_(std::move(key)), watch_(watch) {}
  void send_policy(const heave::policy_t& msg) override {
    if (watch_) watch_->sent_policy(msg.run_id, msg.seq);
    publish(link_.policy_channel, msg);
  }
  void send_command(const heave::command_t& msg) override { publish(link_.command_channel, msg); }

 private:
  template <class Msg>
  void publish(const std::string& channel, Msg msg) {
    if (key_) heave::auth::sign(msg, *key_);
    lcm_.publish(channel, &msg);
  }
  lcm::LCM& lcm_;
  LinkConfig link_;
  std::optional<heave::auth::Key> key_;
  LinkWatch* watch_;
};

struct LcmRunResult {
  bool ok = false;           // ended Done (budget, convergence, Ctrl-C), not Failed
  bool interrupted = false;  // ended by `interrupted` (SIGINT/SIGTERM): the rig was stopped, the run flushed
  std::string outcome;
  long malformed_messages = 0;  // HEAVE_TRIAL/HEAVE_STATUS that did not decode
  long raw_batches = 0;         // HEAVE_RAW batches heard (a rig without --raw sends none)
  std::int64_t raw_lost = 0;    // raw samples that never arrived (Session::raw_samples_lost)
};

// Opens LCM at `url` (throws heave::Error naming it when it cannot) and loads link.key_file when
// set (throws heave::auth::AuthError: missing, group/other-readable, not hex), runs `session` until
// it finishes. `interrupted` is polled: when it becomes true the session stops the rig cleanly (a
// signal that interrupts LCM's wait is not an error). The run fails, after stopping the rig, when
// the rig reports policies of this run that this host never sent (LinkWatch) or when the run
// directory cannot be written (disk full: RunDirError; the log keeps every record written before).
// `make_session` is called once LCM is up, with the port to publish on. With `linger_s` > 0 a run
// that ended Done keeps receiving for `linger_s` of the rig's time (its raw samples' clock, so a
// lockstep rig's simulated time counts) after the session finished, the session still logging
// HEAVE_RAW through its filter: `heave excite`'s spin-down, one stretch of ticks with the flaps.
LcmRunResult run_over_lcm(const std::string& url, const LinkConfig& link,
                          const std::function<std::unique_ptr<Session>(RigPort&)>& make_session,
                          const std::atomic<bool>& interrupted, double linger_s = 0.0);

}  // namespace heave::session
