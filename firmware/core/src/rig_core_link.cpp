// RigCore's LCM side (non-RT): policy and command admission, status snapshots.
#include <cmath>

#include "heave/common/waveform.hpp"
#include "heave/rig/rig_core.hpp"

#include "rig_core_impl.hpp"

namespace heave::rig {

std::string PolicyDecision::summary() const {
  if (accepted && reasons.empty()) return "accepted";
  std::string s = accepted ? "accepted; " : "rejected: ";
  for (std::size_t i = 0; i < reasons.size(); ++i) s += (i ? "; " : "") + reasons[i];
  return s;
}

namespace {
std::string str(std::int64_t v) { return std::to_string(v); }
}  // namespace

PolicyDecision RigCore::submit_policy(const heave::policy_t& msg) {
  Impl& m = *impl_;
  PolicyDecision d;
  d.seq = msg.seq;
  std::lock_guard<std::mutex> lock(m.link_mutex);
  if (m.link_run_id < 0) m.link_run_id = msg.run_id;  // no CENTER/START yet: the first policy names the run
  if (msg.run_id != m.link_run_id)
    d.reasons.push_back("run_id " + str(msg.run_id) + " is not the rig's current run " + str(m.link_run_id) +
                        " (set by the last CENTER/START)");
  if (msg.seq <= m.last_policy_seq)
    d.reasons.push_back("seq " + str(msg.seq) + " is stale or a duplicate: the last accepted seq is " +
                        str(m.last_policy_seq) + " and seq must strictly increase");
  const bool shape_ok = msg.num_params == static_cast<std::int32_t>(heave::Waveform::kNumParams) &&
                        msg.params.size() == heave::Waveform::kNumParams;
  if (!shape_ok)
    d.reasons.push_back("num_params is " + str(msg.num_params) + " with " + str(std::int64_t(msg.params.size())) +
                        " values; exactly 5 are required");
  heave::Waveform w;
  if (shape_ok) {
    w = heave::Waveform(heave::Waveform::to_params(msg.params), msg.period_s, msg.amplitude_m);  // size checked above
    for (const heave::Violation& v : w.validate(m.cfg.limits)) d.reasons.push_back(v.message);
    const double ticks = msg.period_s / m.cfg.control.tick_period_s;
    if (std::isfinite(ticks) && std::abs(ticks - std::round(ticks)) > 1e-6 * std::max(1.0, ticks))
      d.reasons.push_back("period_s = " + std::to_string(msg.period_s) + " is not a whole number of control ticks (" +
                          std::to_string(m.cfg.control.tick_period_s) + " s each)");
  }
  if (d.reasons.empty() && !m.policy_q.push(PolicyEntry{w, msg.run_id, msg.seq}))
    d.reasons.push_back("the rig's policy queue is full (the control loop is not running?)");
  const std::int64_t event = m.event_counter.fetch_add(1, std::memory_order_relaxed);
  if (!d.reasons.empty()) {
    m.rejected_seq = msg.seq;
    m.rejection = "policy seq " + str(msg.seq) + " " + d.summary();
    m.rejection_event = event;
    return d;
  }
  d.accepted = true;
  if (m.last_policy_seq >= 0 && msg.seq > m.last_policy_seq + 1) {
    d.missing = msg.seq - m.last_policy_seq - 1;
    m.seq_gaps += d.missing;
    d.reasons.push_back("gap: seq jumped from " + str(m.last_policy_seq) + " to " + str(msg.seq) + " (" +
                        str(d.missing) + " missing)");
    m.rejection = "policy seq " + str(msg.seq) + " " + d.summary();
    m.rejection_event = event;
  }
  m.last_policy_seq = msg.seq;
  return d;
}

CommandDecision RigCore::submit_command(const heave::command_t& msg) {
  Impl& m = *impl_;
  using C = heave::command_t;
  CommandDecision d;
  // E-stop gets through whatever its seq or run: safety first.
  if (msg.command == C::ESTOP) {
    m.estop_request.store(true, std::memory_order_release);
    m.command_q.push(CommandItem{msg.command, msg.run_id, msg.seq});  // feeds the watchdog if room
    d.accepted = true;
    return d;
  }
  std::lock_guard<std::mutex> lock(m.link_mutex);
  if (msg.command < C::CENTER || msg.command > C::HEARTBEAT) {
    d.reason =
        "unknown command " + str(msg.command) + " (valid: CENTER=1 START=2 STOP=3 ESTOP=4 CLEAR_FAULT=5 HEARTBEAT=6)";
  } else if (msg.seq <= m.last_command_seq) {
    d.reason = "command seq " + str(msg.seq) + " is stale or a duplicate (last " + str(m.last_command_seq) +
               "; seq must strictly increase)";
  } else if (!m.command_q.push(CommandItem{msg.command, msg.run_id, msg.seq})) {
    d.reason = "the rig's command queue is full (the control loop is not running?)";
  }
  if (!d.reason.empty()) {
    m.rejection = d.reason;
    m.rejection_event = m.event_counter.fetch_add(1, std::memory_order_relaxed);
    return d;
  }
  m.last_command_seq = msg.seq;
  if ((msg.command == C::CENTER || msg.command == C::START) && msg.run_id != m.link_run_id) {
    m.link_run_id = msg.run_id;  // a new run: its policies start a fresh seq
    m.last_policy_seq = -1;
  }
  d.accepted = true;
  return d;
}

heave::status_t RigCore::status_snapshot() const {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.link_mutex);
  StatusData d;
  if (m.status_buf.read(d)) m.latest = d;
  const StatusData& s = m.latest;
  heave::status_t st{};
  st.utime = s.utime;
  st.run_id = s.run_id;
  st.state = s.state;
  st.fault_code = static_cast<std::int32_t>(s.fault.code);
  st.fault_message = format_fault(s.fault);
  st.z_m = s.z_m;
  st.z_ref_m = s.z_ref_m;
  st.angle_rad = s.angle_rad;
  st.rate_radps = s.rate_radps;
  st.force_N = s.force_N;
  st.torque_Nm = s.torque_Nm;
  st.policy_seq = s.policy_seq;
  st.pending_seq = s.pending_seq;
  st.rejected_seq = m.rejected_seq;
  st.rejection = m.rejection;
  if (s.refusal && s.refusal_event > m.rejection_event) st.rejection = std::string("command refused: ") + s.refusal;
  st.trial_index = s.trial_index;
  st.ticks = s.ticks;
  st.lost_samples = s.lost_samples;
  return st;
}

}  // namespace heave::rig
