#include "heave/simrig/sim_rig.hpp"

#include <atomic>
#include <chrono>

#include "heave/common/can_bus.hpp"
#include "heave/common/messages.hpp"
#include "heave/common/rig_spec.hpp"
#include "heave/rig/io/control_loop.hpp"

namespace heave::simrig {
namespace {

std::string unique_uri(const std::string& name) {
  static std::atomic<int> counter{0};
  return "inproc:" + name + "-" + std::to_string(++counter);
}

rig::io::LoopOptions lockstep_options() {
  rig::io::LoopOptions o;
  o.clock = rig::io::ClockMode::Lockstep;
  o.answer_timeout = std::chrono::microseconds(0);  // one thread: the answers are already waiting
  return o;
}

}  // namespace

rig::RigConfig simulated_rig_config() {
  rig::RigConfig cfg;
  cfg.calibration.linear_m_per_count = rig_spec::kLinearEncoderCountM;
  cfg.calibration.rotary_counts_per_rev = rig_spec::kRotaryCountsPerRev;
  cfg.calibration.loadcell_N_per_count = 1.0 / rig_spec::kLoadCellCountsPerN;
  cfg.calibration.loadcell_tare_counts = rig_spec::kLoadCellOffsetCounts;
  cfg.calibration.effective_radius_m = rig_spec::kReferenceRadius_m;
  cfg.reward.mass_kg = rig_spec::kRewardMass_kg;
  cfg.centering.stroke_m = rig_spec::kStroke_m;
  cfg.link.raw_samples = false;
  rig::validate_config(cfg);
  return cfg;
}

struct SimRig::Impl {
  explicit Impl(const SimRigOptions& o)
      : plant(o.plant),
        rig_bus(can::open_bus(unique_uri(o.bus_name))),
        dev_bus(can::open_bus(rig_bus->uri())),
        devices(plant, *dev_bus, o.faults, o.plant.seed),
        core(o.rig),
        loop(core, *rig_bus, lockstep_options()),
        record_raw(o.record_raw) {
    devices.boot();
  }

  sim::Plant plant;
  std::unique_ptr<can::Bus> rig_bus, dev_bus;
  sim::DeviceEmulator devices;
  rig::RigCore core;
  rig::io::ControlLoop loop;
  bool record_raw;
  bool devices_alive = true;
  std::int64_t command_seq = 0;
  std::vector<heave::trial_t> trials;
  std::vector<heave::raw_sample_t> raw;
};

SimRig::SimRig(const SimRigOptions& options) : impl_(std::make_unique<Impl>(options)) {}
SimRig::~SimRig() = default;

void SimRig::step_rt() noexcept {
  Impl& r = *impl_;
  r.loop.tick_and_send();
  if (r.devices_alive) r.devices.poll();
  r.loop.await_answers();
}

void SimRig::kill_devices() noexcept { impl_->devices_alive = false; }

void SimRig::step() {
  step_rt();
  drain();
}

void SimRig::drain() {
  Impl& r = *impl_;
  heave::trial_t t;
  while (r.core.pop_trial(t)) r.trials.push_back(t);
  heave::raw_sample_t s;
  while (r.core.pop_raw(s))
    if (r.record_raw) r.raw.push_back(s);
}

void SimRig::run_ticks(std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) step();
}

rig::CommandDecision SimRig::command(std::int8_t cmd, std::int64_t run_id) {
  return impl_->core.submit_command(make_command(run_id, ++impl_->command_seq, cmd));
}

rig::PolicyDecision SimRig::policy(std::int64_t seq, const Waveform& w, std::int64_t run_id) {
  return impl_->core.submit_policy(make_policy(run_id, seq, w));
}

bool SimRig::center(std::int64_t max_ticks) {
  command(heave::command_t::CENTER);
  const auto settled = [&] {
    return state() == std::int8_t{heave::status_t::READY} || state() == std::int8_t{heave::status_t::FAULT};
  };
  return run_until(settled, max_ticks) && state() == std::int8_t{heave::status_t::READY};
}

std::int8_t SimRig::state() const noexcept { return impl_->core.state(); }
// Ticks times the tick, not the loop's integer microseconds: the same bits as a host that counts
// ticks (the learning session's clock).
double SimRig::sim_time_s() const noexcept {
  return static_cast<double>(impl_->loop.iterations()) * impl_->core.config().control.tick_period_s;
}
std::string SimRig::bus_uri() const { return impl_->rig_bus->uri(); }
rig::RigCore& SimRig::core() noexcept { return impl_->core; }
rig::io::ControlLoop& SimRig::loop() noexcept { return impl_->loop; }
sim::Plant& SimRig::plant() noexcept { return impl_->plant; }
sim::DeviceEmulator& SimRig::devices() noexcept { return impl_->devices; }
const std::vector<heave::trial_t>& SimRig::trials() const noexcept { return impl_->trials; }
const std::vector<heave::raw_sample_t>& SimRig::raw() const noexcept { return impl_->raw; }

}  // namespace heave::simrig
