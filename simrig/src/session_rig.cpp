#include "heave/simrig/session_rig.hpp"

#include "heave/simrig/sim_rig.hpp"

namespace heave::simrig {
namespace {

SimRigOptions sim_rig_options(const SessionRigOptions& o) {
  SimRigOptions s;
  s.plant = o.plant ? *o.plant : sim::PlantConfig::for_wing(o.wing);
  s.plant.seed = o.seed;
  s.plant.noise_level = o.noise_level;
  s.rig = simulated_rig_config();
  s.rig.link.raw_samples = o.raw;
  s.bus_name = "heave-session-rig";
  return s;
}

}  // namespace

SessionRig::SessionRig(const SessionRigOptions& options)
    : options_(options), rig_(std::make_unique<SimRig>(sim_rig_options(options))) {
  batch_.samples.resize(heave::raw_batch_t::MAX_SAMPLES);
  batch_.n = 0;  // lcm-gen leaves it uninitialised
  batch_.utime = 0;
}
SessionRig::~SessionRig() = default;

void SessionRig::send_policy(const heave::policy_t& msg) {
  const rig::PolicyDecision d = rig_->core().submit_policy(msg);
  if (!d.accepted) {
    ++rejected_;
    last_rejection_ = d.summary();
  }
}

void SessionRig::send_command(const heave::command_t& msg) { rig_->core().submit_command(msg); }

double SessionRig::sim_time_s() const { return rig_->sim_time_s(); }

// As heave-rig's LCM link does (firmware/io/src/lcm_link.cpp): full batches as they fill.
void SessionRig::drain_raw(session::Session& session) {
  rig::RigCore& core = rig_->core();
  while (core.pop_raw(batch_.samples[static_cast<std::size_t>(batch_.n)])) {
    if (++batch_.n < heave::raw_batch_t::MAX_SAMPLES) continue;
    batch_.utime = batch_.samples.back().utime;
    session.on_raw(batch_);
    batch_.n = 0;
  }
}

bool SessionRig::run(session::Session& session, double max_sim_s) {
  rig::RigCore& core = rig_->core();
  session.start(sim_time_s());
  heave::trial_t trial;
  bool kicked = false;
  while (!session.finished()) {
    if (sim_time_s() > max_sim_s) return false;
    rig_->step_rt();
    // The symmetric wing has a U = 0 fixed point: nudge it when flapping starts, as one would by
    // hand in the tank (the sim's prescribed runs do the same at t = 0).
    if (!kicked && core.state() == heave::status_t::RUNNING) {
      rig_->plant().kick(0.5);
      kicked = true;
    }
    const double t = sim_time_s();
    drain_raw(session);
    while (core.pop_trial(trial)) session.on_trial(trial, t);
    if (rig_->loop().iterations() % options_.status_every_ticks == 0) {
      session.on_status(core.status_snapshot(), t);
      session.poll(t);
    }
  }
  // Let the rig finish its stop so the last period's trial is not left behind.
  const double end_s = sim_time_s() + options_.after_finish_s;
  while (sim_time_s() < end_s) {
    rig_->step_rt();
    drain_raw(session);
  }
  if (batch_.n > 0) {  // the partial batch that ends the drain (on_raw reads n of the samples)
    batch_.utime = batch_.samples[static_cast<std::size_t>(batch_.n - 1)].utime;
    session.on_raw(batch_);
    batch_.n = 0;
  }
  return true;
}

}  // namespace heave::simrig
