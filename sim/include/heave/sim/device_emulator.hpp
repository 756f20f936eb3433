// The four CANopen devices of docs/can.md on a Plant: a CiA 406 linear and rotary encoder, a CiA
// 404 measuring amplifier for the load cell and a CiA 402 servo drive in cyclic synchronous torque,
// each a canopen::Slave (NMT, SDO server, heartbeat, PDOs by whatever mapping the master wrote) with
// the profile's objects (sim/eds/ describes each exactly).
//
// LOCKSTEP CONTRACT: on SYNC the drive applies the controlword and target torque of the last RPDO
// (synchronous RPDO), the emulator advances the plant by one tick (1 ms) with that torque (0 unless
// the drive is in Operation enabled), then every Operational device sends its TPDOs. Heartbeats
// follow 1017h in simulated time (advanced by SYNCs); an EMCY when a fault starts.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "heave/canopen/nmt.hpp"
#include "heave/canopen/slave.hpp"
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
//   sdo-abort=NODE:INDEX[:SUB]   that device aborts every SDO access to the object (08000020h)
//   drive-disable=T         at time T the drive leaves Operation enabled for Switch on disabled
//   heartbeat-stop=NODE:T   that device sends no heartbeat from time T on (its PDOs go on)
//   emcy=NODE:T:CODE        that device sends an EMCY with the (hex) error code at time T
// NODE is linear, rotary, loadcell or drive.
struct FaultSpec {
  double drop_fraction = 0.0;
  std::optional<heave::can::Node> silent;
  double encoder_jump_at_s = -1.0;  // < 0: never
  std::int32_t encoder_jump_counts = 0;
  double over_range_at_s = -1.0;
  double drive_fault_at_s = -1.0;
  std::optional<heave::can::Node> sdo_abort_node;
  std::uint16_t sdo_abort_index = 0;
  std::uint8_t sdo_abort_subindex = 0xFF;  // 0xFF: every subindex
  double drive_disable_at_s = -1.0;
  std::optional<heave::can::Node> heartbeat_stop_node;
  double heartbeat_stop_at_s = -1.0;
  std::optional<heave::can::Node> emcy_node;
  double emcy_at_s = -1.0;
  std::uint16_t emcy_code = 0;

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
  ~DeviceEmulator();
  DeviceEmulator(const DeviceEmulator&) = delete;
  DeviceEmulator& operator=(const DeviceEmulator&) = delete;

  // Handles every frame waiting on the bus; returns how many SYNCs it answered. Never blocks.
  int poll() noexcept;
  // Handles one frame (the bus-free path, for tests).
  void handle(const can_frame& frame) noexcept;
  // Power on: the four devices initialise and send their boot-up (pre-operational, no PDOs).
  void boot() noexcept;

  const EmulatorStats& stats() const noexcept { return stats_; }
  double sim_time_s() const noexcept { return sim_time_s_; }
  double commanded_torque_Nm() const noexcept { return torque_Nm_; }
  bool drive_enabled() const noexcept;  // the power stage is on (Operation enabled)
  bool drive_faulted() const noexcept;
  heave::canopen::NmtState nmt_state(heave::can::Node n) const noexcept;

 private:
  struct Devices;
  void on_sync() noexcept;
  void update_objects() noexcept;
  void check_faults() noexcept;
  void send_emcy(heave::can::Node node, std::uint16_t code) noexcept;
  void send(heave::can::Node from, const can_frame& frame) noexcept;
  void send_all(heave::can::Node from, const heave::canopen::SlaveOutbox& out) noexcept;
  void flush() noexcept;  // hands the frames queued by send() to the bus in one burst
  bool drop_draw() noexcept;
  std::int64_t now_us() const noexcept;

  Plant& plant_;
  heave::can::Bus& bus_;
  FaultSpec faults_;
  std::uint64_t rng_;
  std::unique_ptr<Devices> dev_;
  EmulatorStats stats_{};
  std::array<can_frame, 32> pending_{};  // one SYNC's answer: five TPDOs, heartbeats, an EMCY
  std::size_t pending_count_ = 0;
  double sim_time_s_ = 0.0;
  double torque_Nm_ = 0.0;
  bool over_range_reported_ = false;
  bool jump_active_ = false;
  bool drive_fault_sent_ = false, drive_disable_done_ = false, emcy_sent_ = false;
};

}  // namespace heave::sim
