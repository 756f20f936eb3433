// SimRig: a whole simulated rig in one process and one thread (docs/design.md §2.3) — the plant and
// its emulated CAN devices on one end of an inproc: bus, the firmware's RigCore and ControlLoop
// (lockstep) on the other. Each step: the loop ticks and sends DRIVE_COMMAND + SYNC, the devices
// step the plant and answer, the loop collects the answers. This is the one place that wires the
// simulator and the firmware together: heave demo, heave simulate, heave bench, the integration and
// end-to-end tests and the firmware benchmarks all use it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "heave/common/waveform.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/rig/config.hpp"
#include "heave/rig/io/control_loop.hpp"
#include "heave/rig/rig_core.hpp"
#include "heave/sim/device_emulator.hpp"
#include "heave/sim/plant.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace heave::simrig {

struct SimRigOptions {
  sim::PlantConfig plant = sim::PlantConfig::for_wing(sim::Wing::Rigid);
  rig::RigConfig rig{};
  sim::FaultSpec faults{};
  std::string bus_name = "simrig";  // made unique per instance
  bool record_raw = false;          // keep every HEAVE_RAW sample in raw()
};

// The rig configuration that matches the simulated hardware's calibration (heave/common/rig_spec.hpp);
// raw 1 kHz samples off, since nobody logs HEAVE_RAW in one process.
rig::RigConfig simulated_rig_config();

class SimRig {
 public:
  explicit SimRig(const SimRigOptions& options);
  ~SimRig();
  SimRig(const SimRig&) = delete;
  SimRig& operator=(const SimRig&) = delete;

  // One tick. No allocation on this path (the allocation test counts it).
  void step_rt() noexcept;
  // The devices vanish (heave-sim killed, CAN cable pulled): nobody answers any more.
  void kill_devices() noexcept;
  // One tick plus draining the core's outgoing queues into trials()/raw().
  void step();
  void drain();
  // Steps until pred() holds or max_ticks pass; true when it held.
  template <class Pred>
  bool run_until(Pred pred, std::int64_t max_ticks) {
    for (std::int64_t i = 0; i < max_ticks; ++i) {
      if (pred()) return true;
      step();
    }
    return pred();
  }
  void run_ticks(std::int64_t n);

  // The host's messages, built as heave learn builds them (heave/common/messages.hpp). command()
  // numbers its commands itself.
  rig::CommandDecision command(std::int8_t cmd, std::int64_t run_id = 1);
  rig::PolicyDecision policy(std::int64_t seq, const Waveform& w, std::int64_t run_id = 1);
  // CENTER and run until READY (or a fault / timeout); true when READY.
  bool center(std::int64_t max_ticks = 60000);

  std::int8_t state() const noexcept;
  double sim_time_s() const noexcept;  // simulated time since construction [s]
  std::string bus_uri() const;
  rig::RigCore& core() noexcept;
  rig::io::ControlLoop& loop() noexcept;
  sim::Plant& plant() noexcept;
  sim::DeviceEmulator& devices() noexcept;
  const std::vector<heave::trial_t>& trials() const noexcept;
  const std::vector<heave::raw_sample_t>& raw() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heave::simrig
