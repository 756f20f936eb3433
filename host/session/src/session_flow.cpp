// The policy stream's upkeep: a policy lost on its way to the rig is sent again under a new seq,
// and the stop tests (budget, convergence) run after every flap. Part of Session (session.hpp).
#include <cstdio>

#include "heave/session/session.hpp"

namespace heave::session {
namespace {

using heave::status_t;

// A flap, then statuses this long after it that show nothing pending: the policy sent was lost.
constexpr double kLostPolicyWait_periods = 0.25;

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g %%", v);
  return buf;
}

}  // namespace

void Session::resend_lost_policy(const status_t& s, double now_s) {
  // The rig still runs the last flap's policy with nothing pending, though a newer one went out
  // before that flap ended: the newer one never arrived.
  if (s.state != status_t::RUNNING || s.pending_seq >= 0 || s.policy_seq != last_flap_seq_) return;
  if (now_s - last_flap_s_ < kLostPolicyWait_periods * config_.policy.period_s) return;
  auto it = candidates_.upper_bound(last_flap_seq_);
  while (it != candidates_.end() && !(it->second.sent && it->second.flaps == 0 && !it->second.told)) ++it;
  // Sent after the repeat flap: it may still be on its way.
  if (it == candidates_.end() || it->second.sent_s > last_flap_s_) return;
  // UDP drops it when a receive buffer overflows (a loaded host, a flood of HEAVE_RAW). Under a new
  // seq, so a late copy of the old one is only stale at the rig, and its flaps foreign here.
  const std::int64_t lost = it->first;
  Candidate c = std::move(it->second);
  candidates_.erase(it);
  c.sent = false;
  const std::int64_t seq = next_seq_++;
  candidates_.emplace(seq, std::move(c));
  note("policy seq " + std::to_string(lost) + " never reached the rig (it still repeats seq " +
       std::to_string(s.policy_seq) + " with nothing pending): sent again as seq " + std::to_string(seq));
  send_candidate(seq, now_s);
}

void Session::check_stop() {
  if (stop_requested_) return;
  // The rig finishes the period it is in after STOP: stop one flap early so the last is the budget's.
  if (progress_.flaps + 1 >= config_.stop.max_flaps) {
    request_stop("flap budget of " + std::to_string(config_.stop.max_flaps) + " reached");
    return;
  }
  const int w = config_.stop.convergence_window;
  const std::int64_t n = progress_.trials;
  if (w <= 0 || n < 2 * w || n - convergence_ref_trial_ < w) return;
  // Converged when the moving average over the last window gained less than tol (relative) on
  // the window before it. recent_rewards_ holds at least the last 2w trials.
  const std::size_t k = recent_rewards_.size();
  double now = 0.0, before = 0.0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(w); ++i) {
    now += recent_rewards_[k - 1 - i];
    before += recent_rewards_[k - 1 - static_cast<std::size_t>(w) - i];
  }
  convergence_ref_trial_ = n;
  if (before > 0.0 && (now - before) / before < config_.stop.convergence_tol)
    request_stop("converged: the last " + std::to_string(w) + " trials' mean reward gained " +
                 percent(100.0 * (now - before) / before) + " on the " + std::to_string(w) + " before");
}

void Session::request_stop(const std::string& why) {
  if (stop_requested_) return;
  stop_requested_ = true;
  stop_reason_ = why;
  note("stop requested: " + why);
  outcome_ = why;
}

}  // namespace heave::session
