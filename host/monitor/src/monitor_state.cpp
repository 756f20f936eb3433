#include "heave/monitor/monitor_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include <nlohmann/json.hpp>

#include "heave/common/rig_spec.hpp"
#include "heave/common/waveform.hpp"

namespace heave::monitor {

using nlohmann::json;

namespace {

constexpr std::size_t kMaxPolicies = 256;       // seqs kept to look up the one a trial ran
constexpr std::size_t kMaxPeriodSamples = 400;  // measured points per period sent to the page
constexpr double kGapTicks = 20.0;              // more samples missing than this: drawn as a gap
constexpr std::size_t kMaxFlaps = 200'000;      // history kept for a late page (a run is ~1000)
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct KnownPolicy {
  std::array<double, heave::Waveform::kNumParams> params{};
  double period_s = 0.0;
  double amplitude_m = 0.0;
  bool well_sized = false;  // num_params == 5
};

struct Flap {
  double reward = 0.0, avg = kNaN, best = kNaN, speed_mps = 0.0;
  bool priming = false;
};

double finite_or_nan(double v) { return std::isfinite(v) ? v : kNaN; }  // JSON has no inf: null

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();

// True (and `last` moved to `at_us`) when kSignalsPeriodUs have passed since `last`, or it never was.
bool due(std::int64_t& last, std::int64_t at_us) {
  if (last != kNever && at_us - last < kSignalsPeriodUs) return false;
  last = at_us;
  return true;
}

}  // namespace

const char* state_name(int state) {
  static constexpr std::array<const char*, 7> kNames{"IDLE",     "CENTERING", "READY", "RUNNING",
                                                     "STOPPING", "FAULT",     "ESTOP"};
  return state >= 0 && state < static_cast<int>(kNames.size()) ? kNames[static_cast<std::size_t>(state)] : "?";
}

std::string fault_name(int fault_code, const std::string& fault_message) {
  if (fault_code == 0) return "";
  const auto colon = fault_message.find(':');  // heave-rig's format_fault: "NAME: summary (...)"
  if (colon == std::string::npos || colon == 0) return "fault " + std::to_string(fault_code);
  return fault_message.substr(0, colon);
}

struct MonitorState::Impl {
  MonitorSettings settings;
  std::int64_t run_id = -1;
  std::vector<Flap> flaps;
  MonitorCounts counts;
  std::deque<double> window;  // the last kAverageWindow learning rewards
  double window_sum = 0.0;
  // Priming (docs/monitor.md §2): the flaps after a START that run the bring-up's first policy.
  bool in_priming = false;
  bool have_bringup = false;
  std::array<double, heave::Waveform::kNumParams> bringup_params{};
  std::int64_t last_trial_index = -1;
  std::map<std::int64_t, KnownPolicy> policies;
  std::int64_t shown_policy_seq = -1;
  json policy = nullptr;  // the last `policy` update's data
  // The measured period under way from HEAVE_RAW: phase, z, z_ref.
  std::vector<double> raw_phase, raw_z, raw_zref;
  std::int64_t raw_seq = -1;
  std::int64_t last_period_at_us = kNever;
  json period = nullptr;
  bool period_unsent = false;
  bool raw_synced = false;  // a boundary has been seen
  bool have_status = false;
  heave::status_t status;
  std::int64_t last_signals_at_us = kNever;
  json status_json = nullptr;
  std::deque<json> log;
  std::int64_t first_at_us = -1;
  std::int64_t last_at_us = -1;
  std::int64_t last_seq = -1;
  double rig_time_s = 0.0;

  double elapsed_s(std::int64_t at_us) const {
    return first_at_us < 0 ? 0.0 : static_cast<double>(at_us - first_at_us) * 1e-6;
  }

  json counts_json() const {
    json c{{"flaps", counts.flaps},
           {"priming_flaps", counts.priming_flaps},
           {"learning_flaps", counts.learning_flaps},
           {"missed_flaps", counts.missed_flaps},
           {"budget", settings.budget_flaps},
           {"rig_time_s", rig_time_s},
           {"elapsed_s", last_at_us < 0 ? 0.0 : elapsed_s(last_at_us)}};
    c["last_seq"] = last_seq >= 0 ? json(last_seq) : json(nullptr);
    c["remaining"] = settings.budget_flaps > 0
                         ? json(std::max<std::int64_t>(0, settings.budget_flaps - counts.learning_flaps))
                         : json(nullptr);
    return c;
  }

  Update log_line(std::int64_t at_us, const char* kind, std::string text) {
    json line{{"t_s", elapsed_s(at_us)}, {"kind", kind}, {"text", std::move(text)}};
    log.push_back(line);
    while (log.size() > kMaxLogLines) log.pop_front();
    return {"log", line.dump()};
  }

  void reset_run(std::int64_t new_run_id) {
    const MonitorSettings keep = settings;
    std::deque<json> keep_log = std::move(log);
    *this = Impl{};
    settings = keep;
    log = std::move(keep_log);
    run_id = new_run_id;
  }

  // Trials the rig counted (trial_index) that never arrived: HEAVE_TRIAL is UDP.
  std::int64_t missed(const heave::trial_t& m) const {
    const bool same_bringup = last_trial_index >= 0 && m.trial_index > last_trial_index;
    return same_bringup ? m.trial_index - last_trial_index - 1 : 0;
  }

  bool decide_priming(const heave::trial_t& m) {
    const bool first_seen = last_trial_index < 0;
    if (m.trial_index == 0 || (!first_seen && m.trial_index < last_trial_index)) {  // a START: a bring-up
      in_priming = settings.priming;
      have_bringup = false;
    } else if (first_seen) {
      in_priming = false;  // joined mid-run: its priming, if any, is over or cannot be told
    }
    last_trial_index = m.trial_index;
    if (!in_priming) return false;
    const auto it = policies.find(m.policy_seq);
    if (it == policies.end()) return true;  // not heard: keep the verdict
    if (!have_bringup) {
      bringup_params = it->second.params;
      have_bringup = true;
    } else if (it->second.params != bringup_params) {
      in_priming = false;  // the first candidate: learning has begun
    }
    return in_priming;
  }

  Flap add_flap(const heave::trial_t& m, bool priming) {
    Flap f;
    f.reward = finite_or_nan(m.reward);
    f.speed_mps = m.period_s > 0.0 ? finite_or_nan(m.distance_m / m.period_s) : kNaN;
    f.priming = priming;
    ++counts.flaps;
    counts.last_reward = m.reward;
    if (priming) {
      ++counts.priming_flaps;
    } else {
      ++counts.learning_flaps;
      window.push_back(m.reward);
      window_sum += m.reward;
      if (window.size() > static_cast<std::size_t>(kAverageWindow)) {
        window_sum -= window.front();
        window.pop_front();
      }
      counts.moving_average = window_sum / static_cast<double>(window.size());
      counts.best_reward = counts.learning_flaps == 1 ? m.reward : std::max(counts.best_reward, m.reward);
      f.avg = finite_or_nan(counts.moving_average);
      f.best = finite_or_nan(counts.best_reward);
    }
    if (flaps.size() < kMaxFlaps) flaps.push_back(f);
    return f;
  }

  std::optional<Update> policy_update(std::int64_t seq) {
    const auto it = policies.find(seq);
    if (it == policies.end() || seq == shown_policy_seq) return std::nullopt;
    shown_policy_seq = seq;
    const KnownPolicy& p = it->second;
    const heave::Waveform w(p.params, p.period_s, p.amplitude_m);
    std::vector<float> phase, z;
    for (int i = 0; i <= kWaveformPoints; ++i) {
      const double t = p.period_s * i / kWaveformPoints;
      phase.push_back(static_cast<float>(t));
      z.push_back(static_cast<float>(w.z(t)));
    }
    policy = json{{"seq", seq},
                  {"period_s", p.period_s},
                  {"amplitude_m", p.amplitude_m},
                  {"params", p.params},
                  {"phase_s", phase},
                  {"z_m", z},
                  {"valid", p.well_sized && w.well_formed()}};
    return Update{"policy", policy.dump()};
  }

  // The newest period goes to the page at most 5 times a second; a newer one waits for the next
  // message after that, so the last period of a run is shown too.
  void push_period_if_due(std::int64_t at_us, std::vector<Update>& out) {
    if (period_unsent && due(last_period_at_us, at_us)) {
      period_unsent = false;
      out.push_back({"period", period.dump()});
    }
  }

  void build_period() {
    const std::size_t n = raw_phase.size();
    const std::size_t stride = (n + kMaxPeriodSamples - 1) / kMaxPeriodSamples;
    const double tick_s = heave::rig_spec::kTick_s;
    std::vector<float> phase, z, zref;
    for (std::size_t i = 0; i < n; ++i) {
      // Samples lost in transit: a gap in the line, not a straight one across it.
      const bool gap = i > 0 && raw_phase[i] - raw_phase[i - 1] > kGapTicks * tick_s;
      if (gap) {
        phase.push_back(static_cast<float>(raw_phase[i - 1]));
        z.push_back(std::numeric_limits<float>::quiet_NaN());
        zref.push_back(std::numeric_limits<float>::quiet_NaN());
      }
      if (!gap && i % stride != 0 && i + 1 != n) continue;  // the boundary sample always closes it
      phase.push_back(static_cast<float>(raw_phase[i]));
      z.push_back(static_cast<float>(raw_z[i]));
      zref.push_back(static_cast<float>(raw_zref[i]));
    }
    period = json{{"seq", raw_seq}, {"n", counts.periods}, {"phase_s", phase}, {"z_m", z}, {"z_ref_m", zref}};
    period_unsent = true;
  }
};

MonitorState::MonitorState(MonitorSettings settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = std::move(settings);
}

MonitorState::~MonitorState() = default;

std::vector<Update> MonitorState::on_trial(const heave::trial_t& m, std::int64_t at_us) {
  Impl& s = *impl_;
  std::vector<Update> out;
  if (s.run_id >= 0 && m.run_id != s.run_id) {
    s.reset_run(m.run_id);
    out.push_back(s.log_line(at_us, "state", "new run " + std::to_string(m.run_id)));
    out.push_back(snapshot());
  }
  s.run_id = m.run_id;
  if (s.first_at_us < 0) s.first_at_us = at_us;
  s.last_at_us = at_us;
  s.last_seq = m.policy_seq;
  if (std::isfinite(m.period_s) && m.period_s > 0.0) s.rig_time_s += m.period_s;
  if (const std::int64_t lost = s.missed(m); lost > 0) {
    s.counts.missed_flaps += lost;
    out.push_back(s.log_line(at_us, "loss",
                             std::to_string(lost) + " HEAVE_TRIAL not heard before trial_index " +
                                 std::to_string(m.trial_index) + " (lost in transit)"));
  }
  const bool priming = s.decide_priming(m);
  const Flap f = s.add_flap(m, priming);
  if (auto p = s.policy_update(m.policy_seq)) out.push_back(std::move(*p));
  json j{{"n", s.counts.flaps},
         {"trial_index", m.trial_index},
         {"seq", m.policy_seq},
         {"reward", f.reward},
         {"avg", f.avg},
         {"best", f.best},
         {"speed_mps", f.speed_mps},
         {"priming", priming},
         {"flags", m.flags},
         {"t_s", s.elapsed_s(at_us)},
         {"counts", s.counts_json()}};
  out.push_back({"trial", j.dump()});
  s.push_period_if_due(at_us, out);
  return out;
}

std::vector<Update> MonitorState::on_policy(const heave::policy_t& m, std::int64_t /*at_us*/) {
  Impl& s = *impl_;
  KnownPolicy p;
  p.well_sized =
      m.num_params == static_cast<int>(heave::Waveform::kNumParams) && m.params.size() == heave::Waveform::kNumParams;
  if (p.well_sized) std::copy(m.params.begin(), m.params.end(), p.params.begin());
  p.period_s = m.period_s;
  p.amplitude_m = m.amplitude_m;
  s.policies[m.seq] = p;
  while (s.policies.size() > kMaxPolicies) s.policies.erase(s.policies.begin());
  return {};
}

std::vector<Update> MonitorState::on_raw(const heave::raw_sample_t& m, std::int64_t at_us) {
  Impl& s = *impl_;
  std::vector<Update> out;
  if (!(m.phase_s >= 0.0)) {  // outside a period (-1): no period under way
    s.raw_phase.clear(), s.raw_z.clear(), s.raw_zref.clear();
    return out;
  }
  // phase 0 is the boundary: its sample closes the period under way and opens the next (design §3.2).
  // A phase that goes back is one too, whose sample was lost (HEAVE_RAW is UDP at 1 kHz or faster).
  const bool boundary = m.phase_s == 0.0 || (!s.raw_phase.empty() && m.phase_s < s.raw_phase.back());
  if (boundary && s.raw_phase.size() >= 2) {
    if (m.phase_s == 0.0) {
      const auto p = s.policies.find(s.raw_seq);  // the boundary is at the period's end
      s.raw_phase.push_back(p != s.policies.end() ? p->second.period_s : s.raw_phase.back() + heave::rig_spec::kTick_s);
      s.raw_z.push_back(m.z_m);
      s.raw_zref.push_back(m.z_ref_m);
    }
    ++s.counts.periods;
    s.build_period();
  }
  if (boundary) {
    s.raw_phase.clear(), s.raw_z.clear(), s.raw_zref.clear();
    s.raw_seq = m.policy_seq;
    s.raw_synced = true;
  }
  if (!s.raw_synced) return out;  // joined mid-period: wait for a boundary
  s.raw_phase.push_back(m.phase_s);
  s.raw_z.push_back(m.z_m);
  s.raw_zref.push_back(m.z_ref_m);
  s.push_period_if_due(at_us, out);
  return out;
}

std::vector<Update> MonitorState::on_raw(const heave::raw_batch_t& m, std::int64_t at_us) {
  std::vector<Update> out;
  const std::size_t count = std::min(m.samples.size(), static_cast<std::size_t>(std::max<int>(m.n, 0)));
  for (std::size_t i = 0; i < count; ++i)
    for (auto& u : on_raw(m.samples[i], at_us)) out.push_back(std::move(u));
  return out;
}

std::vector<Update> MonitorState::on_status(const heave::status_t& m, std::int64_t at_us) {
  Impl& s = *impl_;
  std::vector<Update> out;
  const heave::status_t was = s.status;
  const bool first = !s.have_status;
  if (first || m.state != was.state)
    out.push_back(s.log_line(at_us, "state",
                             first ? std::string("state ") + state_name(m.state)
                                   : std::string("state ") + state_name(was.state) + " -> " + state_name(m.state)));
  if (m.fault_code != (first ? 0 : was.fault_code) || (m.fault_code != 0 && m.fault_message != was.fault_message)) {
    out.push_back(m.fault_code != 0
                      ? s.log_line(at_us, "fault", "fault " + std::to_string(m.fault_code) + " " + m.fault_message)
                      : s.log_line(at_us, "state", "fault cleared"));
  }
  const bool rejection_changed = m.rejected_seq != was.rejected_seq || m.rejection != was.rejection;
  if (!m.rejection.empty() && (first || rejection_changed))
    out.push_back(
        s.log_line(at_us, "rejection", "rejected seq " + std::to_string(m.rejected_seq) + ": " + m.rejection));
  const bool changed = first || !out.empty() || rejection_changed;
  s.push_period_if_due(at_us, out);
  s.status = m;
  s.have_status = true;
  s.counts.state = m.state;
  if (!due(s.last_signals_at_us, at_us) && !changed) return out;
  s.status_json = json{{"state", m.state},
                       {"state_name", state_name(m.state)},
                       {"fault_code", m.fault_code},
                       {"fault_name", fault_name(m.fault_code, m.fault_message)},
                       {"fault_message", m.fault_message},
                       {"rejected_seq", m.rejected_seq},
                       {"rejection", m.rejection},
                       {"policy_seq", m.policy_seq},
                       {"pending_seq", m.pending_seq},
                       {"trial_index", m.trial_index},
                       {"z_m", finite_or_nan(m.z_m)},
                       {"rate_radps", finite_or_nan(m.rate_radps)},
                       {"deadline_misses", m.deadline_misses},
                       {"lost_samples", m.lost_samples},
                       {"version", m.version},
                       {"t_s", s.elapsed_s(at_us)}};
  out.push_back({"status", s.status_json.dump()});
  return out;
}

Update MonitorState::snapshot() const {
  const Impl& s = *impl_;
  json reward = json::array(), avg = json::array(), best = json::array(), speed = json::array(),
       priming = json::array();
  for (const Flap& f : s.flaps) {
    reward.push_back(f.reward);
    avg.push_back(f.avg);
    best.push_back(f.best);
    speed.push_back(f.speed_mps);
    priming.push_back(f.priming);
  }
  json j{{"source", s.settings.source},
         {"run_id", s.run_id},
         {"flaps", {{"reward", reward}, {"avg", avg}, {"best", best}, {"speed_mps", speed}, {"priming", priming}}},
         {"counts", s.counts_json()},
         {"policy", s.policy},
         {"period", s.period},
         {"status", s.status_json},
         {"log", json(std::vector<json>(s.log.begin(), s.log.end()))}};
  return {"snapshot", j.dump()};
}

MonitorCounts MonitorState::counts() const { return impl_->counts; }

}  // namespace heave::monitor
