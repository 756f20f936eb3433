#include "heave/simrig/closed_loop.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "heave/common/error.hpp"
#include "heave/simrig/sim_rig.hpp"

namespace heave::simrig {
namespace {

[[noreturn]] void fail(SimRig& rig, const std::string& what) {
  const heave::status_t st = rig.core().status_snapshot();
  throw heave::Error(what + " (rig state " + std::to_string(int(rig.state())) +
                     (st.fault_message.empty() ? std::string() : ": " + st.fault_message) + ")");
}

void submit(SimRig& rig, const Waveform& w, std::int64_t seq) {
  if (const auto d = rig.policy(seq, w); !d.accepted)
    throw PolicyRejected("the rig rejects the waveform: " + d.summary());
}

// One lockstep tick; nobody logs the 1 kHz samples here.
void step(SimRig& rig) {
  rig.step_rt();
  heave::raw_sample_t r;
  while (rig.core().pop_raw(r)) {
  }
}

// The rig's trial as flap `flap`'s record; changed[seq - 1]: whether policy seq was a change.
sim::FlapRecord to_record(const heave::trial_t& t, int flap, const sim::PlantConfig& plant_cfg,
                          const std::vector<bool>& changed) {
  sim::FlapRecord r;
  r.flap = flap;
  r.reward = t.reward;
  r.distance_m = t.distance_m;
  r.work_J = t.work_J;
  r.mean_speed_mps = t.period_s > 0 ? t.distance_m / t.period_s : 0.0;
  r.reynolds = r.mean_speed_mps * plant_cfg.wing_params.chord_m / plant_cfg.kinematic_viscosity_m2ps;
  r.flags = static_cast<std::uint32_t>(t.flags);  // trial_t flags (docs/design.md §3.3)
  const auto s = static_cast<std::size_t>(t.policy_seq);
  if (s >= 1 && s <= changed.size() && !changed[s - 1])
    r.flags &= ~static_cast<std::uint32_t>(heave::trial_t::POLICY_CHANGED);  // a re-send
  return r;
}

}  // namespace

std::vector<sim::FlapRecord> run_closed_loop(const sim::PlantConfig& plant_cfg, const rig::RigConfig& rig_cfg,
                                             const Waveform& w, int flaps, int warmup_flaps, double kick_radps,
                                             ClosedLoopStats* stats) {
  // The host's next policy at every boundary: the same one (a re-send).
  return run_closed_loop(
      plant_cfg, rig_cfg, [&w](int) -> const Waveform& { return w; }, flaps, warmup_flaps, kick_radps, stats);
}

std::vector<sim::FlapRecord> run_closed_loop(const sim::PlantConfig& plant_cfg, const rig::RigConfig& rig_cfg,
                                             const PolicySchedule& schedule, int flaps, int warmup_flaps,
                                             double kick_radps, ClosedLoopStats* stats) {
  SimRigOptions options;
  options.plant = plant_cfg;
  options.rig = rig_cfg;
  options.bus_name = "heave-simulate";
  SimRig rig(options);
  const double dt = rig_cfg.control.tick_period_s;
  if (const auto d = rig.command(heave::command_t::CENTER); !d.accepted) fail(rig, "command refused: " + d.reason);
  const auto max_centering = static_cast<std::int64_t>(std::ceil(rig_cfg.centering.timeout_s / dt)) + 1000;
  std::int64_t ticks = 0;
  while (rig.state() != heave::status_t::READY) {
    if (rig.state() == heave::status_t::FAULT || ++ticks > max_centering) fail(rig, "centering failed");
    step(rig);
  }
  if (stats) stats->centering_s = double(ticks) * dt;
  // changed[seq - 1]: whether policy seq is a new object of the schedule (else a re-send).
  std::vector<bool> changed{true};
  const Waveform* sent = &schedule(0);
  submit(rig, *sent, 1);
  if (const auto d = rig.command(heave::command_t::START); !d.accepted) fail(rig, "command refused: " + d.reason);
  rig.plant().kick(kick_radps);
  for (int i = 0; i < 10 && rig.state() != heave::status_t::RUNNING; ++i, ++ticks) step(rig);  // applied next tick
  std::vector<sim::FlapRecord> out;
  const int total = warmup_flaps + flaps;
  const auto period_ticks = static_cast<std::int64_t>(std::llround(sent->period_s() / dt));
  const auto max_ticks = ticks + (total + 2) * period_ticks;
  int done = 0;
  while (done < total) {
    if (rig.state() != heave::status_t::RUNNING || ++ticks > max_ticks) fail(rig, "the run stopped");
    step(rig);
    if (rig.core().wants_next_policy()) {
      const auto seq = static_cast<std::int64_t>(changed.size()) + 1;
      const Waveform* next = &schedule(static_cast<int>(seq - 1));
      if (next->period_s() != sent->period_s())  // the tick budget and the cycle assume one period
        throw std::invalid_argument("run_closed_loop: the schedule's period " + std::to_string(seq - 1) + " lasts " +
                                    std::to_string(next->period_s()) + " s, the others " +
                                    std::to_string(sent->period_s()) + " s; all its policies must share one period");
      changed.push_back(next != sent);
      sent = next;
      submit(rig, *next, seq);
    }
    heave::trial_t t;
    while (rig.core().pop_trial(t)) {
      if (++done <= warmup_flaps) continue;
      out.push_back(to_record(t, done - warmup_flaps, plant_cfg, changed));
    }
  }
  if (stats) stats->ticks = ticks;
  return out;
}

}  // namespace heave::simrig
