// The four CAN devices of docs/design.md §3.4 (linear encoder, rotary encoder, load cell, drive) on a Plant.
//
// LOCKSTEP CONTRACT: on SYNC with counter k the emulator advances the plant by one tick (1 ms) with
// the most recent DRIVE_COMMAND's torque (0 when disabled or faulted), then sends the four PDOs
// echoing k. DRIVE_COMMAND frames only set the torque for the next step. Each device sends a
// heartbeat every 100 ms of simulated time and an EMCY when a fault starts. Frames are built with
// heave::can::encode/decode only.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "heave/common/can_bus.hpp"
#include "heave/common/can_frames.hpp"
#include "heave/sim/plant.hpp"

namespace heave::sim {

// Faults to inject, for the firmware's tests. Times are simulated seconds since the first SYNC.
// Text form (heave-sim --fault), comma-separated, any subset:
//   drop=0.05               drop this fraction of the devices' frames (seeded)
//   silence=linear|rotary|loadcell|drive   that device never answers
//   encoder-jump=T:COUNTS   from time T the linear encoder reads COUNTS more
//   overrange=T             from time T the load cell reports over-range (and EMCY)
//   drive-fault=T           at time T the drive faults: power stage off, status fault, EMCY
struct FaultSpec {
  double drop_fraction = 0.0;
  std::optional<heave::can::Node> silent;
  double encoder_jump_at_s = -1.0;  // < 0: never
  std::int32_t encoder_jump_counts = 0;
  double over_range_at_s = -1.0;
  double drive_fault_at_s = -1.0;

  // Throws std::invalid_argument naming the bad item and the accepted forms.
  static FaultSpec parse(std::string_view text);
};

struct EmulatorStats {
  std::uint64_t syncs = 0;
  std::uint64_t drive_commands = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;  // by the drop fault
  std::uint64_t send_failures = 0;
  std::uint64_t ignored = 0;  // frames that were not for the devices
};

class DeviceEmulator {
 public:
  DeviceEmulator(Plant& plant, heave::can::Bus& bus, const FaultSpec& faults = {}, std::uint64_t seed = 1) noexcept;

  // Handles every frame waiting on the bus; returns how many SYNCs it answered. Never blocks.
  int poll() noexcept;
  // Handles one frame (the bus-free path, for tests).
  void handle(const can_frame& frame) noexcept;
  // Sends the boot-up heartbeats (NMT state 0x00) of the four devices.
  void boot() noexcept;

  const EmulatorStats& stats() const noexcept { return stats_; }
  double sim_time_s() const noexcept { return sim_time_s_; }
  double commanded_torque_Nm() const noexcept { return torque_Nm_; }
  bool drive_enabled() const noexcept { return enabled_; }
  bool drive_faulted() const noexcept { return drive_faulted_; }

 private:
  void on_sync(std::uint8_t counter) noexcept;
  void send_pdos(std::uint8_t counter) noexcept;
  void send_heartbeats() noexcept;
  void check_faults() noexcept;
  void send_emcy(heave::can::Node node, std::uint16_t code) noexcept;
  void send(heave::can::Node from, const can_frame& frame) noexcept;
  void flush() noexcept;  // hands the frames queued by send() to the bus in one burst
  bool drop_draw() noexcept;

  Plant& plant_;
  heave::can::Bus& bus_;
  FaultSpec faults_;
  std::uint64_t rng_;
  EmulatorStats stats_{};
  std::array<can_frame, 16> pending_{};  // one SYNC's answer: four PDOs, heartbeats, an EMCY
  std::size_t pending_count_ = 0;
  double sim_time_s_ = 0.0;
  double next_heartbeat_s_ = 0.0;
  double torque_Nm_ = 0.0;
  bool enabled_ = false;
  bool drive_faulted_ = false;
  bool over_range_reported_ = false;
  bool jump_active_ = false;
};

}  // namespace heave::sim
