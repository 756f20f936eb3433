// Session state machine: bring-up, streaming, attribution, faults and stop. The learner it runs is
// session_learner.cpp's; persistence (checkpoint and resume) lives in session_state.cpp.
#include "heave/session/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>

#include "heave/common/clock.hpp"
#include "heave/common/messages.hpp"

namespace heave::session {
namespace {

// A learner's vector as the span the waveform and the message builders take.
std::span<const double> values_of(const Eigen::VectorXd& v) { return {v.data(), static_cast<std::size_t>(v.size())}; }

constexpr double kClearWait_s = 2.0;  // CLEAR_FAULT not taken within this: try again or give up
using heave::command_t;
using heave::status_t;
using heave::trial_t;

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

}  // namespace

const char* flap_use_name(FlapUse u) {
  switch (u) {
    case FlapUse::Counted:
      return "counted";
    case FlapUse::Settle:
      return "settle";
    case FlapUse::TransientSkipped:
      return "transient-skipped";
    case FlapUse::Repeat:
      return "repeat";
    case FlapUse::Foreign:
      return "foreign";
    case FlapUse::Paused:
      return "paused";
    case FlapUse::Priming:
      return "priming";
  }
  return "?";
}

const char* Session::phase_name(Phase p) {
  switch (p) {
    case Phase::WaitRig:
      return "wait-rig";
    case Phase::Clearing:
      return "clearing";
    case Phase::Centering:
      return "centering";
    case Phase::Priming:
      return "priming";
    case Phase::Running:
      return "running";
    case Phase::Paused:
      return "paused";
    case Phase::Stopping:
      return "stopping";
    case Phase::Done:
      return "done";
    case Phase::Failed:
      return "failed";
  }
  return "?";
}

Session::Session(const LearnConfig& config, RunDirectory* dir, RigPort& rig, SessionObserver* observer)
    : config_(config),
      dir_(dir),
      rig_(rig),
      observer_(observer),
      learner_(std::make_unique<heave::learning::WeightPerturbation>(learner_config(config))),
      raw_filter_(config.log) {
  keep_mean_within_limits();
  run_id_ = config_.run_id != 0 ? config_.run_id : heave::clock::wall_us();
  // Wall-clock based, so a resumed host's commands still count as newer than the old host's.
  command_seq_ = heave::clock::wall_us();
  progress_.max_flaps = config_.stop.max_flaps;
}

Session::~Session() = default;

void Session::keep_mean_within_limits() {
  // docs/design.md §6.1: the mean stays a policy the rig would run.
  const PolicyConfig& p = config_.policy;
  learner_->set_feasible(
      [period_s = p.period_s, amplitude_m = p.amplitude_m, limits = p.limits](const Eigen::VectorXd& w) {
        return Waveform(Waveform::to_params(values_of(w)), period_s, amplitude_m).validate(limits).empty();
      });
}

Waveform Session::mean_waveform() const {
  const Eigen::VectorXd& mean = learner_->mean();
  return Waveform(Waveform::to_params(values_of(mean)), config_.policy.period_s, config_.policy.amplitude_m);
}

void Session::note(const std::string& text) {
  if (dir_) dir_->note(text);
  if (observer_) observer_->on_note(text);
}

void Session::set_phase(Phase p, const std::string& why) {
  if (p == phase_) return;
  phase_ = p;
  phase_since_s_ = now_s_;
  if (p == Phase::Running) last_flap_s_ = now_s_;
  if (p == Phase::Priming) begin_priming();
  note(std::string("phase ") + phase_name(p) + (why.empty() ? "" : ": " + why));
}

void Session::command(std::int8_t cmd, double now_s) {
  const command_t m = make_command(run_id_, command_seq_++, cmd, heave::clock::wall_us());
  if (dir_ && cmd != command_t::HEARTBEAT) dir_->log_command(m);
  rig_.send_command(m);
  last_heartbeat_s_ = now_s;
}

std::int64_t Session::new_candidate() {
  const std::int64_t seq = next_seq_++;
  Candidate c;
  // The host checks the rig's limits too: a draw the rig would refuse is withdrawn and drawn again
  // (the same as the rig never having run it; an antithetic pair starts again).
  for (int tries = 0;; ++tries) {
    c.ask = learner_->ask();
    const Waveform::Params p = Waveform::to_params(values_of(c.ask.policy));
    const auto v = Waveform(p, config_.policy.period_s, config_.policy.amplitude_m).validate(config_.policy.limits);
    if (v.empty()) break;
    ++host_rejected_;
    // With the optimum on a limit, about every other draw is refused (docs/design.md §6.2): a note
    // each time would grow session.log without bound, so the first and every 1000th are noted.
    if (host_rejected_ == 1 || host_rejected_ % kNoteEveryHostRefusals == 0)
      note("host refused a draw (" + std::to_string(host_rejected_) + " so far): " + v.front().message);
    if (tries >= 50) break;  // let the rig have the last word and say why
    learner_->withdraw(c.ask);
  }
  candidates_.emplace(seq, std::move(c));
  return seq;
}

void Session::send_candidate(std::int64_t seq, double now_s) {
  Candidate& c = candidates_.at(seq);
  const policy_t m = make_policy(run_id_, seq, values_of(c.ask.policy), config_.policy.period_s,
                                 config_.policy.amplitude_m, heave::clock::wall_us());
  c.sent = true;
  c.sent_s = now_s;
  // The candidate is in a checkpoint before the rig can run it, so resume can always tell it.
  checkpoint();
  if (dir_) dir_->log_policy(m);
  rig_.send_policy(m);
  last_heartbeat_s_ = now_s;
}

bool Session::awaiting_sent_policy() const {
  for (auto it = candidates_.upper_bound(last_flap_seq_); it != candidates_.end(); ++it)
    if (it->second.sent && it->second.flaps == 0) return true;
  return false;
}

std::int64_t Session::executing_seq() const {
  // The oldest sent candidate that has not run all its flaps is what the rig is running.
  const int n = config_.flaps_per_candidate();
  for (const auto& [seq, c] : candidates_)
    if (c.sent && c.flaps < n) return seq;
  return -1;
}

void Session::maybe_send_next(double now_s) {
  // The late hold protects a sent policy the rig may still swap in; once the rig has refused every
  // such policy there is nothing to wait for, and holding would repeat the last one for ever.
  if (late_hold_ && !awaiting_sent_policy()) late_hold_ = false;
  if (phase_ != Phase::Running || stop_requested_ || late_hold_) return;
  if (progress_.flaps + 1 >= config_.stop.max_flaps) return;  // the budget ends before it could run
  const int n = config_.flaps_per_candidate();
  const std::int64_t exec = executing_seq();
  int queued = 0;
  for (const auto& [seq, c] : candidates_)
    if (c.sent && seq > exec && exec >= 0) ++queued;
  const int remaining = exec >= 0 ? n - candidates_.at(exec).flaps : 0;
  // One period ahead: the next policy goes out while the executing one starts its last flap.
  if (exec < 0 || (remaining <= 1 && queued == 0)) send_candidate(new_candidate(), now_s);
}

void Session::start(double now_s) {
  now_s_ = now_s;
  phase_since_s_ = now_s;
  last_status_s_ = now_s;
  last_flap_s_ = now_s;
  note("session start, run_id " + std::to_string(run_id_));
  if (learner_->config().learning_rate < config_.learner.learning_rate)
    note(fmt("prior: learning rate %.3g", learner_->config().learning_rate) +
         fmt(" (from %.3g)", config_.learner.learning_rate) +
         fmt(": the model's curvature caps it so that the mean settles at most %.0f %% below the model's optimum "
             "(docs/design.md §6.5)",
             100.0 * kPriorStationaryLoss));
  if (dir_)
    if (auto w = disk_space_warning(dir_->path(), config_, config_.stop.max_flaps - progress_.flaps)) note(*w);
  command(command_t::HEARTBEAT, now_s);
}

void Session::on_status(const status_t& s, double now_s) {
  now_s_ = now_s;
  last_status_s_ = now_s;
  const bool changed = s.state != rig_state_;
  rig_state_ = s.state;
  if (changed && dir_) dir_->log_status(s);
  if (s.state == status_t::FAULT || s.state == status_t::ESTOP)
    last_fault_ = std::string(s.state == status_t::ESTOP ? "ESTOP" : "FAULT") + " code " +
                  std::to_string(s.fault_code) + ": " + s.fault_message;
  if (changed && (s.state == status_t::FAULT || s.state == status_t::ESTOP)) note("rig " + last_fault_);

  if (priming_rejected(s)) {
    outcome_ = "the rig rejected the start policy: " + s.rejection;
    set_phase(Phase::Failed, outcome_);
    return;
  }
  // A policy the rig refused: note why, forget the candidate (the rig keeps the current one).
  auto rej = candidates_.find(s.rejected_seq);
  if (rej != candidates_.end() && rej->second.flaps == 0 && rej->second.sent) {
    note("rig rejected policy seq " + std::to_string(s.rejected_seq) + ": " + s.rejection);
    forget(rej);
    if (++rig_refusals_in_a_row_ >= kMaxRigRefusalsInARow && phase_ == Phase::Running) {
      outcome_ = "the rig refused " + std::to_string(rig_refusals_in_a_row_) +
                 " policies in a row (its limits are not the host's [policy.limits]?): " + s.rejection;
      command(command_t::STOP, now_s);  // the rig keeps no policy of a failed run running
      set_phase(Phase::Failed, outcome_);
      return;
    }
    if (phase_ == Phase::Priming) {
      set_phase(Phase::Failed, "the rig rejected the start policy: " + s.rejection);
      outcome_ = "the rig rejected the start policy: " + s.rejection;
      return;
    }
  }

  switch (phase_) {
    case Phase::WaitRig:
    case Phase::Clearing:
    case Phase::Paused:
      if (s.state == status_t::FAULT || s.state == status_t::ESTOP) {
        if (phase_ == Phase::Clearing) break;  // CLEAR_FAULT sent, waiting for it to take
        if (stop_requested_) {
          set_phase(Phase::Done, "stopped while the rig was faulted");
          break;
        }
        if (fault_clears_ >= config_.link.max_fault_clears) {
          outcome_ = "rig fault not cleared (" + std::to_string(fault_clears_) + " clears used): " + s.fault_message;
          set_phase(Phase::Failed, outcome_);
          break;
        }
        ++fault_clears_;
        forget_all();  // what was in flight will not run
        command(command_t::CLEAR_FAULT, now_s);
        set_phase(Phase::Clearing, "clearing fault " + std::to_string(s.fault_code));
      } else if (s.state == status_t::IDLE) {
        command(command_t::CENTER, now_s);
        set_phase(Phase::Centering, "");
      } else if (s.state == status_t::READY && s.run_id > 0 && s.run_id != run_id_) {
        // Left READY by another run: the rig takes policies of the run its last CENTER/START named
        // (docs/design.md §3.3), so centre again under ours before the first policy.
        command(command_t::CENTER, now_s);
        set_phase(Phase::Centering, "rig ready for run " + std::to_string(s.run_id) + ": centring for ours");
      } else if (s.state == status_t::READY) {
        set_phase(Phase::Priming, "");
      } else if (s.state == status_t::RUNNING) {
        command(command_t::STOP, now_s);  // someone else's run: stop it and start ours
        set_phase(Phase::Clearing, "rig was running, stopping it first");
      }
      break;
    case Phase::Centering:
      if (s.state == status_t::READY)
        set_phase(Phase::Priming, "rig centred");
      else if (s.state == status_t::FAULT || s.state == status_t::ESTOP)
        set_phase(Phase::Paused, "fault while centring");
      break;
    case Phase::Priming:
      if (s.state == status_t::FAULT || s.state == status_t::ESTOP) {
        forget_all();
        set_phase(Phase::Paused, "rig fault " + std::to_string(s.fault_code) + " while priming: " + s.fault_message);
      } else if (priming_running_ && (s.state == status_t::READY || s.state == status_t::IDLE)) {
        set_phase(Phase::WaitRig, "rig left RUNNING by itself while priming (state " + std::to_string(s.state) + ")");
      }
      break;
    case Phase::Running:
      if (late_hold_ && s.state == status_t::RUNNING && s.policy_seq > last_flap_seq_ &&
          candidates_.count(s.policy_seq)) {
        late_hold_ = false;  // the late policy (or a later one) is running now
        drop_skipped_before(s.policy_seq);
        maybe_send_next(now_s);
      }
      resend_lost_policy(s, now_s);
      if (s.state == status_t::FAULT || s.state == status_t::ESTOP) {
        set_phase(Phase::Paused, "rig fault " + std::to_string(s.fault_code) + ": " + s.fault_message);
      } else if (s.state == status_t::READY || s.state == status_t::IDLE) {
        forget_all();
        set_phase(Phase::WaitRig, "rig left RUNNING by itself (state " + std::to_string(s.state) + ")");
      }
      break;
    case Phase::Stopping:
      if (s.state != status_t::RUNNING && s.state != status_t::STOPPING) set_phase(Phase::Done, stop_reason_);
      break;
    case Phase::Done:
    case Phase::Failed:
      break;
  }
  if (phase_ == Phase::Priming) prime_on_status(s, now_s);
}

FlapUse Session::classify(const trial_t& m, Candidate* c, double& weight) const {
  weight = 0.0;
  if (m.run_id == run_id_ && is_priming_seq(m.policy_seq)) return FlapUse::Priming;
  if (!c || m.run_id != run_id_) return FlapUse::Foreign;
  const int n = config_.flaps_per_candidate();
  const int settle = n - config_.trial.flaps_per_trial;
  if (c->flaps >= n || c->told) return FlapUse::Repeat;  // the rig repeated it: next policy was late
  if (c->flaps < settle) return FlapUse::Settle;
  const bool transient = (m.flags & (int32_t{trial_t::TRANSIENT} | int32_t{trial_t::POLICY_CHANGED})) != 0;
  if (transient && config_.trial.transient == TransientMode::Skip) return FlapUse::TransientSkipped;
  weight = (transient && config_.trial.transient == TransientMode::DownWeight) ? config_.trial.transient_weight : 1.0;
  if (m.flags & int32_t{trial_t::NO_ENERGY}) weight = 0.0;  // reward 0 there says nothing
  return FlapUse::Counted;
}

void Session::on_trial(const trial_t& m, double now_s) {
  now_s_ = now_s;
  last_flap_s_ = now_s;
  if (dir_) dir_->log_trial(m);  // on disk before anything uses it
  process_flap(m, false);
  check_stop();
  if (phase_ == Phase::Running && !stop_requested_)
    maybe_send_next(now_s);
  else if (phase_ == Phase::Priming && priming_running_ && !primed_ && !stop_requested_)
    send_priming_policy(now_s);  // the next priming flap, one period ahead like a candidate
  else
    checkpoint();
  if (stop_requested_ && (phase_ == Phase::Running || phase_ == Phase::Priming)) begin_stop(stop_reason_, now_s);
}

void Session::process_flap(const trial_t& m, bool replay) {
  ++trials_logged_;
  const bool repeat_of_last = m.policy_seq == last_flap_seq_;
  late_hold_ = false;
  if (m.trial_index > last_rig_trial_ + 1 && last_rig_trial_ >= 0) {
    const auto missing = m.trial_index - last_rig_trial_ - 1;
    gaps_ += missing;
    note("gap: rig trials " + std::to_string(last_rig_trial_ + 1) + ".." + std::to_string(m.trial_index - 1) +
         " never arrived (" + std::to_string(missing) + " missing)");
  }
  last_rig_trial_ = m.trial_index;
  auto it = candidates_.find(m.policy_seq);
  Candidate* c = it == candidates_.end() ? nullptr : &it->second;
  if (c != nullptr && !repeat_of_last) rig_refusals_in_a_row_ = 0;
  double weight = 0.0;
  const FlapUse use = classify(m, c, weight);
  if (use == FlapUse::Priming) {
    priming_flap(m, replay);  // neither a trial nor in the budget
    return;
  }
  ++progress_.flaps;
  if (c && use != FlapUse::Repeat) ++c->flaps;
  // After a repeat the rig may or may not hold the late policy: wait for its status to say which
  // policy runs before sending another (else the late one could be overwritten unseen).
  if (use == FlapUse::Repeat && repeat_of_last) late_hold_ = true;
  last_flap_seq_ = m.policy_seq;
  if (c && (m.flags & int32_t{trial_t::POLICY_LATE}))
    note("late policy: the rig repeated seq " + std::to_string(m.policy_seq));
  if (use == FlapUse::Counted && std::isfinite(m.reward)) {
    c->sum_w += weight;
    c->sum_wr += weight * m.reward;
    ++c->counted;
  }
  if (c) drop_skipped_before(m.policy_seq);
  flap_row(m, use, weight);
  progress_.last_reward = m.reward;
  progress_.last_use = use;
  if (c && use == FlapUse::Counted && c->counted >= config_.trial.flaps_per_trial) finish_trial(m.policy_seq, *c);
  if (!replay && observer_) observer_->on_progress(progress_);
}

void Session::drop_skipped_before(std::int64_t seq) {
  // Candidates older than one the rig ran that never ran themselves: rejected or overwritten.
  for (auto o = candidates_.begin(); o != candidates_.end() && o->first < seq;) {
    if (o->second.told) {
      o = candidates_.erase(o);
    } else if (o->second.sent && o->second.flaps == 0) {
      ++skipped_;
      note("policy seq " + std::to_string(o->first) + " never ran, or its flaps never arrived");
      o = forget(o);
    } else {
      ++o;
    }
  }
}

Session::CandidateIt Session::forget(CandidateIt it) {
  if (!it->second.told) learner_->withdraw(it->second.ask);
  return candidates_.erase(it);
}

void Session::forget_all() {
  for (auto it = candidates_.begin(); it != candidates_.end();) it = forget(it);
}

void Session::finish_trial(std::int64_t seq, Candidate& c) {
  const double raw = c.sum_w > 0.0 ? c.sum_wr / c.sum_w : 0.0;
  // One flap, down-weighted: the learner shrinks its update by the weight (online and episodic:
  // r' = b + w (r - b); antithetic: the pair's difference), and the log shows the reward it used.
  const double weight = config_.trial.flaps_per_trial == 1 && c.sum_w > 0.0 && c.sum_w < 1.0 ? c.sum_w : 1.0;
  double reward = raw;
  c.told = true;
  if (c.sum_w > 0.0) {
    reward = learner_->tell(c.ask, raw, weight);
    recent_rewards_.push_back(reward);
    if (recent_rewards_.size() > recent_capacity()) recent_rewards_.pop_front();
    best_reward_ = progress_.trials == 0 ? reward : std::max(best_reward_, reward);
    ++progress_.trials;
  }
  const double avg = moving_average();
  progress_.moving_average = avg;
  progress_.best_reward = best_reward_;
  if (c.sum_w > 0.0 && observer_) observer_->on_trial(progress_.trials, reward);
  last_finished_seq_ = seq;
  // Kept (told) until a later policy's flap arrives, so a late repeat of it is recognised.
  if (dir_) {
    std::string row = std::to_string(progress_.trials) + "," + std::to_string(progress_.flaps) + "," +
                      std::to_string(seq) + "," + fmt("%.9g", reward) + "," + std::to_string(c.counted) + "," +
                      fmt("%.9g", avg) + "," + fmt("%.9g", best_reward_);
    for (Eigen::Index i = 0; i < c.ask.policy.size(); ++i) row += "," + fmt("%.9g", c.ask.policy[i]);
    for (Eigen::Index i = 0; i < learner_->mean().size(); ++i) row += "," + fmt("%.9g", learner_->mean()[i]);
    // The baseline: the learner's estimate of the mean policy's reward (heave plot draws it).
    row += learner_->has_baseline() ? "," + fmt("%.9g", learner_->baseline()) : std::string(",nan");
    dir_->append_trial_row(row + "\n");
  }
}

void Session::flap_row(const trial_t& m, FlapUse use, double weight) {
  if (!dir_) return;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%lld,%lld,%lld,%lld,%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%s,%.3g\n",
                static_cast<long long>(progress_.flaps), static_cast<long long>(m.utime),
                static_cast<long long>(m.run_id), static_cast<long long>(m.trial_index),
                static_cast<long long>(m.policy_seq), m.reward, m.distance_m, m.work_J, m.tracking_rms_m,
                m.mean_rate_radps, m.period_s, m.flags, flap_use_name(use), weight);
  dir_->append_flap_row(buf);
}

void Session::begin_stop(const std::string& why, double now_s) {
  command(command_t::STOP, now_s);
  set_phase(Phase::Stopping, why);
  if (learner_->config().max_step > 0.0)  // how often the step cap bound (docs/design.md §6.1)
    note("learner: " + std::to_string(learner_->capped_updates()) + " of " + std::to_string(learner_->updates()) +
         fmt(" updates capped at max_step = %g perturbations (counted since this process started)",
             learner_->config().max_step));
}

void Session::poll(double now_s) {
  now_s_ = now_s;
  if (finished()) return;
  if (stop_requested_) {
    if (phase_ == Phase::Running || phase_ == Phase::Priming || phase_ == Phase::Centering)
      begin_stop(stop_reason_, now_s);
    else if (phase_ == Phase::WaitRig || phase_ == Phase::Clearing || phase_ == Phase::Paused)
      set_phase(Phase::Done, stop_reason_);
  }
  if (now_s - last_heartbeat_s_ >= config_.link.heartbeat_s) command(command_t::HEARTBEAT, now_s);
  const double stop_timeout_s = 5.0 * config_.policy.period_s + config_.link.rig_timeout_s;
  if (phase_ == Phase::Clearing && now_s - phase_since_s_ > kClearWait_s)
    set_phase(Phase::Paused, "fault persists after CLEAR_FAULT: rig " + last_fault_);
  if (phase_ == Phase::Stopping && now_s - phase_since_s_ > stop_timeout_s) {
    set_phase(Phase::Done, stop_reason_ + " (the rig did not confirm the stop)");
    return;
  }
  auto fail = [&](const std::string& why) {
    outcome_ = why;
    set_phase(Phase::Failed, why);
  };
  if (now_s - last_status_s_ > config_.link.rig_timeout_s)
    fail("no HEAVE_STATUS from the rig for " + fmt("%.1f s", now_s - last_status_s_) +
         " (is heave-rig running on the same LCM URL?)");
  else if (phase_ == Phase::Centering && now_s - phase_since_s_ > config_.link.center_timeout_s)
    fail("the rig did not reach READY within " + fmt("%.0f s", config_.link.center_timeout_s) + " of CENTER");
  else if ((phase_ == Phase::Running || (phase_ == Phase::Priming && priming_running_)) &&
           now_s - last_flap_s_ > config_.link.trial_timeout_s + config_.policy.period_s)
    fail("no HEAVE_TRIAL for " + fmt("%.1f s", now_s - last_flap_s_) + " while running");
}

}  // namespace heave::session
