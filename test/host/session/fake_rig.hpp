// A scripted rig for the session's unit tests: the director's contract (IDLE -> CENTERING -> READY
// -> RUNNING, double-buffered policies swapped at period boundaries, POLICY_LATE when none is
// pending, TRANSIENT on the first flap after a change) without any physics. The reward is a
// smooth function of the waveform's shape, maximal at the triangle, so learning has somewhere to go.
// The distance (the plate's speed, as period_s = 1 s) is the reward, or spins up toward it from START.
// Knobs inject the faults the session must handle.
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "heave/session/session.hpp"

namespace heave::session::testing {

class FakeRig final : public RigPort {
 public:
  // --- knobs ---
  std::set<std::int64_t> delay_seq;         // these policies arrive one period late
  std::set<std::int64_t> reject_seq;        // these are rejected with a reason
  std::set<std::int64_t> lose_seq;          // these never arrive (a dropped datagram)
  std::set<std::int64_t> drop_trial_index;  // these trials are never delivered
  std::int64_t fault_at_trial = -1;         // FAULT after this trial index
  bool fault_sticks = false;                // CLEAR_FAULT does not clear it
  double constant_reward = -1.0;            // >= 0: every flap rewards this
  double reward_step = 0.0;                 // added per period run, so flaps of one policy differ
  std::int64_t utime_base = 0;              // added to every trial's utime (tell rigs apart)
  double spin_up_flaps = 0.0;  // > 0: distance (speed) rises as 1 − e^(−n/τ) over the periods since START
  std::function<double(const Waveform&)> reward_of_shape;  // set: the reward of a flap, in place of the triangle's
  std::optional<WaveformLimits> limits;  // set: refuse a policy beyond these, as heave-rig does (§3.1)

  // --- what happened ---
  std::vector<std::int64_t> executed;   // policy seq of every period run
  std::vector<std::int64_t> sent_seqs;  // every policy received
  std::vector<std::int8_t> commands;    // every non-heartbeat command received
  std::int64_t trial_index = 0;

  void send_policy(const heave::policy_t& m) override {
    sent_seqs.push_back(m.seq);
    if (lose_seq.count(m.seq)) return;
    if (delay_seq.count(m.seq)) {
      delayed_ = m;
      return;
    }
    accept(m);
  }
  void send_command(const heave::command_t& c) override {
    if (c.command != heave::command_t::HEARTBEAT) commands.push_back(c.command);
    using S = heave::status_t;
    switch (c.command) {
      case heave::command_t::CENTER:
        if (state_ == S::IDLE) {
          state_ = S::CENTERING;
          center_left_ = 2;
        }
        break;
      case heave::command_t::START:
        if (state_ == S::READY && pending_) {
          state_ = S::RUNNING;
          swap_in();
          trial_index = 0;
          since_start_ = 0;
        }
        break;
      case heave::command_t::STOP:
        if (state_ == S::RUNNING) stop_after_period_ = true;
        break;
      case heave::command_t::CLEAR_FAULT:
        if (state_ == S::FAULT && !fault_sticks) state_ = S::IDLE;
        break;
      default:
        break;
    }
  }

  heave::status_t status() {
    using S = heave::status_t;
    if (state_ == S::CENTERING && --center_left_ <= 0) {
      state_ = S::READY;
      executing_.reset();
    }
    heave::status_t s{};
    s.state = state_;
    s.fault_code = state_ == S::FAULT ? 42 : 0;
    s.fault_message = state_ == S::FAULT ? "injected fault" : "";
    s.policy_seq = executing_ ? executing_->seq : -1;
    s.pending_seq = pending_ ? pending_->seq : -1;
    s.rejected_seq = rejected_seq_;
    s.rejection = rejection_;
    s.trial_index = trial_index;
    return s;
  }

  // Runs one period if RUNNING; returns its trial unless dropped.
  std::optional<heave::trial_t> period() {
    using S = heave::status_t;
    if (state_ != S::RUNNING || !executing_) return std::nullopt;
    heave::trial_t t{};
    t.run_id = executing_->run_id;
    t.trial_index = trial_index++;
    t.utime = utime_base + 1000000 * static_cast<std::int64_t>(executed.size()) + 7;
    t.policy_seq = executing_->seq;
    t.period_s = executing_->period_s;
    t.reward = reward_of(*executing_) + reward_step * static_cast<double>(executed.size());
    ++since_start_;
    t.distance_m = t.reward * (spin_up_flaps > 0.0 ? 1.0 - std::exp(-since_start_ / spin_up_flaps) : 1.0);
    t.work_J = 1.0;
    t.num_samples = 1001;
    t.flags = flags_next_;
    executed.push_back(executing_->seq);
    // Boundary: swap in the pending policy, or repeat (late) when there is none.
    if (stop_after_period_) {
      state_ = S::READY;
      stop_after_period_ = false;
    } else if (pending_) {
      swap_in();
    } else {
      flags_next_ = int32_t{heave::trial_t::POLICY_LATE};
    }
    // A delayed policy lands during the next period: too late for this boundary.
    if (delayed_) {
      accept(*delayed_);
      delayed_.reset();
    }
    if (fault_at_trial >= 0 && t.trial_index == fault_at_trial) {
      state_ = S::FAULT;
      fault_at_trial = -1;
      pending_.reset();
    }
    if (drop_trial_index.count(t.trial_index)) return std::nullopt;
    return t;
  }

  std::int8_t state() const { return state_; }
  // The reward a policy with these knots earns (before reward_step).
  double reward_of_knots(const std::vector<double>& knots, double period_s, double amplitude_m) const {
    heave::policy_t m{};
    m.params = knots;
    m.period_s = period_s;
    m.amplitude_m = amplitude_m;
    return reward_of(m);
  }
  void fault_now() {
    state_ = heave::status_t::FAULT;
    pending_.reset();
  }

 private:
  void accept(const heave::policy_t& m) {
    if (reject_seq.count(m.seq) || m.num_params != 5) {
      rejected_seq_ = m.seq;
      rejection_ = "knots beyond travel (test)";
      return;
    }
    if (limits) {
      const auto v = Waveform(Waveform::to_params(m.params), m.period_s, m.amplitude_m).validate(*limits);
      if (!v.empty()) {
        rejected_seq_ = m.seq;
        rejection_ = v.front().message;
        return;
      }
    }
    pending_ = m;
  }
  void swap_in() {
    executing_ = pending_;
    pending_.reset();
    flags_next_ = int32_t{heave::trial_t::POLICY_CHANGED} | int32_t{heave::trial_t::TRANSIENT};
  }
  double reward_of(const heave::policy_t& m) const {
    if (constant_reward >= 0.0) return constant_reward;
    const Waveform w(Waveform::to_params(m.params), m.period_s, m.amplitude_m);
    if (reward_of_shape) return reward_of_shape(w);
    const Waveform tri = Waveform::from_preset(Preset::Triangle, m.period_s, m.amplitude_m);
    return 1.0 - shape_distance(w, tri);
  }

  std::int8_t state_ = heave::status_t::IDLE;
  int center_left_ = 0;
  bool stop_after_period_ = false;
  std::optional<heave::policy_t> executing_, pending_, delayed_;
  std::int64_t rejected_seq_ = -1;
  std::string rejection_;
  std::int32_t flags_next_ = 0;
  int since_start_ = 0;
};

// Runs the session against the fake rig until it finishes or `max_periods` pass. Time advances
// one period per rig period, plus status polls between.
inline void drive(Session& s, FakeRig& rig, int max_periods = 100000, double period_s = 1.0) {
  double t = 0.0;
  s.start(t);
  for (int i = 0; i < max_periods && !s.finished(); ++i) {
    s.on_status(rig.status(), t);
    s.poll(t);
    for (int k = 0; k < 2; ++k) s.on_status(rig.status(), t);  // the rig publishes status often
    if (s.finished()) break;
    if (auto tr = rig.period()) s.on_trial(*tr, t);
    t += rig.state() == heave::status_t::RUNNING ? period_s : 0.1;
    s.on_status(rig.status(), t);
    s.poll(t);
  }
}

}  // namespace heave::session::testing
