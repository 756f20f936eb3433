// heave learn's loop over LCM.
#include "heave/session/lcm_session.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <utility>

#include "heave/common/clock.hpp"
#include "heave/common/error.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/common/messages.hpp"
#include "heave/raw_batch_t.hpp"

namespace heave::session {
namespace {

using heave::clock::mono_s;

constexpr int kReceiveWait_ms = 20;         // one pass of the loop: LCM's wait, then the session's poll
constexpr double kStopResend_s = 1.0;       // after a write failure: STOP again until the rig confirms
constexpr double kStopRampMargin_s = 15;    // the rig's stop: the period under way, the ramp, settling
constexpr double kLingerWallMargin_s = 10;  // a lingering receive's wait past its rig time [s]

// LCM's handlers call the session. An exception must not cross LCM's C code, so it is kept and
// rethrown by the loop; after a failed write the handlers only keep the rig's state.
class Handlers {
 public:
  Handlers(Session& s, LinkWatch& watch, long& malformed) : s_(s), watch_(watch), malformed_(malformed) {}
  void on_trial(const lcm::ReceiveBuffer* rb, const std::string& /*channel*/) {
    heave::trial_t m;
    if (!decoded(m, rb) || detached_ || error_) return;
    if (auto a = watch_.on_trial(m)) alarm_ = *a;
    guarded([&] { s_.on_trial(m, mono_s()); });
  }
  void on_status(const lcm::ReceiveBuffer* rb, const std::string& /*channel*/) {
    heave::status_t m;
    if (!decoded(m, rb)) return;
    rig_state_ = m.state;
    if (detached_ || error_) return;
    if (auto a = watch_.on_status(m)) alarm_ = *a;
    guarded([&] { s_.on_status(m, mono_s()); });
  }
  void on_raw(const lcm::ReceiveBuffer* rb, const std::string& /*channel*/) {
    if (!decoded(raw_, rb) || detached_ || error_) return;  // raw_: its vector's capacity is reused
    if (raw_.n > 0 && !raw_.samples.empty()) last_raw_utime_ = raw_.samples.back().utime;
    ++raw_batches_;
    guarded([&] { s_.on_raw(raw_); });
  }
  std::int64_t last_raw_utime() const { return last_raw_utime_; }  // rig time; 0 before the first
  long raw_batches() const { return raw_batches_; }
  std::exception_ptr take_error() { return std::exchange(error_, nullptr); }
  const std::optional<std::string>& alarm() const { return alarm_; }
  void detach() { detached_ = true; }
  int rig_state() const { return rig_state_; }

 private:
  std::int64_t last_raw_utime_ = 0;
  long raw_batches_ = 0;
  template <typename F>
  void guarded(F&& f) {
    try {
      f();
    } catch (...) {
      error_ = std::current_exception();
    }
  }
  // lcm-gen's decoders throw (std::length_error) on a negative array count: a crafted message must
  // count as malformed, not end the run.
  template <typename M>
  bool decoded(M& m, const lcm::ReceiveBuffer* rb) {
    try {
      if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) return true;
    } catch (const std::exception&) {
    }
    ++malformed_;
    return false;
  }

  Session& s_;
  LinkWatch& watch_;
  long& malformed_;
  std::exception_ptr error_;
  std::optional<std::string> alarm_;
  heave::raw_batch_t raw_;
  bool detached_ = false;
  int rig_state_ = -1;
};

// One pass of LCM's wait. A signal (Ctrl-C) ends select() with EINTR: that is the interrupt
// arriving, not a failure of the link (docs/faults.md, "SIGTERM / SIGINT to heave learn").
void receive(lcm::LCM& lcm, const std::string& url) {
  if (lcm.handleTimeout(kReceiveWait_ms) < 0 && errno != EINTR)
    throw heave::Error("LCM at '" + url + "' failed while receiving: " + std::strerror(errno));
}

bool moving(int state) { return state == heave::status_t::RUNNING || state == heave::status_t::STOPPING; }

// The run directory cannot take another record (disk full): the session is abandoned where it
// stands, and the rig is stopped directly so it does not wait for its host watchdog
// (docs/faults.md, "log disk full"). What was written before stays as it is.
std::string stop_after_write_failure(lcm::LCM& lcm, const std::string& url, RigPort& port, Handlers& h,
                                     const Session& session, const std::string& what) {
  h.detach();
  const double wait_s = 5.0 * session.mean_waveform().period_s() + kStopRampMargin_s;
  const double t0 = mono_s();
  double last_stop = -1e9;
  bool heard = false;
  while (mono_s() - t0 < wait_s) {
    if (mono_s() - last_stop >= kStopResend_s) {
      // Command seqs start at the wall clock in µs (docs/design.md §3.3): now is above all sent.
      const std::int64_t now_us = heave::clock::wall_us();
      port.send_command(make_command(session.run_id(), now_us, heave::command_t::STOP, now_us));
      last_stop = mono_s();
    }
    receive(lcm, url);
    if (h.rig_state() >= 0 && !moving(h.rig_state()) && last_stop > t0) {
      heard = true;
      break;
    }
  }
  return "the run directory cannot be written (" + what + "); " +
         (heard ? std::string("the rig was stopped")
                : "the rig did not confirm the STOP within " + std::to_string(static_cast<int>(wait_s)) + " s") +
         "; the log holds every flap and trial written before the failure. Free space, then continue with "
         "heave learn --resume RUN_DIR";
}

// After a Done session: receive until the rig's raw samples have advanced `linger_s` past where they
// were, or the wall clock has waited that long plus a margin (a rig that stopped sending raw);
// an interrupt ends it early. The session logs what arrives; returns a note for the outcome.
std::string linger(lcm::LCM& lcm, const std::string& url, Handlers& h, double linger_s,
                   const std::atomic<bool>& interrupted) {
  const std::int64_t from_us = h.last_raw_utime();
  const double t0 = mono_s();
  double heard_s = 0.0;
  while (mono_s() - t0 < linger_s + kLingerWallMargin_s && !interrupted.load()) {
    receive(lcm, url);
    if (std::exception_ptr e = h.take_error()) std::rethrow_exception(e);
    if (from_us > 0) heard_s = 1e-6 * static_cast<double>(h.last_raw_utime() - from_us);
    if (heard_s >= linger_s) return "";
  }
  char note[160];
  std::snprintf(note, sizeof note, "; raw samples of %.1f s of the %.1f s after the run were logged%s", heard_s,
                linger_s, interrupted.load() ? " (interrupted)" : " (the rig's raw stream stopped)");
  return note;
}

}  // namespace

LcmRunResult run_over_lcm(const std::string& url, const LinkConfig& link,
                          const std::function<std::unique_ptr<Session>(RigPort&)>& make_session,
                          const std::atomic<bool>& interrupted, double linger_s) {
  lcm::LCM lcm(url);
  if (!lcm.good())
    throw heave::Error("cannot open LCM at '" + url +
                       "' (expected e.g. udpm://239.255.76.67:7667?ttl=0; a udpm URL needs a multicast route)");
  std::optional<heave::auth::Key> key;
  if (!link.key_file.empty()) key = heave::auth::load_key_file(link.key_file);  // refuses a readable-by-others file
  LinkWatch watch;
  LcmRigPort port(lcm, link, std::move(key), &watch);
  std::unique_ptr<Session> session = make_session(port);
  LcmRunResult result;
  Handlers h(*session, watch, result.malformed_messages);
  heave::lcm_subscribe<&Handlers::on_trial>(lcm, link.trial_channel, &h);
  heave::lcm_subscribe<&Handlers::on_status>(lcm, link.status_channel, &h);
  heave::lcm_subscribe<&Handlers::on_raw>(lcm, link.raw_channel, &h);  // logged per config.log
  bool stop_noted = false, alarm_noted = false;
  std::string linger_note;
  try {
    session->start(mono_s());
    while (!session->finished()) {
      if (h.alarm() && !alarm_noted) {
        session->request_stop(*h.alarm());
        alarm_noted = true;
      }
      if (interrupted.load() && !stop_noted) {
        session->request_stop("interrupted (Ctrl-C or SIGTERM)");
        stop_noted = true;
        result.interrupted = !alarm_noted;
      }
      receive(lcm, url);
      if (std::exception_ptr e = h.take_error()) std::rethrow_exception(e);
      session->poll(mono_s());
    }
    if (linger_s > 0.0 && session->phase() == Session::Phase::Done && !h.alarm())
      linger_note = linger(lcm, url, h, linger_s, interrupted);
  } catch (const RunDirError& e) {
    result.outcome = stop_after_write_failure(lcm, url, port, h, *session, e.what());
    return result;
  }
  result.raw_batches = h.raw_batches();
  result.raw_lost = session->raw_samples_lost();
  result.ok = session->phase() == Session::Phase::Done && !h.alarm();
  result.outcome = (h.alarm() ? *h.alarm() : session->outcome()) + linger_note;
  if (result.ok && result.interrupted)
    result.outcome += ": the rig was stopped and the run saved (heave learn --resume RUN_DIR continues it)";
  return result;
}

}  // namespace heave::session
