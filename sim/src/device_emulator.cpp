// The four CAN devices on a Plant, in lockstep with the rig's SYNC (see the header's contract).
#include "heave/sim/device_emulator.hpp"

#include <cmath>

#include "heave/common/splitmix64.hpp"

namespace heave::sim {

using heave::can::Node;

namespace {
constexpr double kHeartbeatPeriod_s = 0.1;
constexpr std::uint16_t kDriveFaultCode = 0x2310;  // the drive's own code for the injected fault
constexpr Node kDevices[] = {Node::LinearEncoder, Node::RotaryEncoder, Node::LoadCell, Node::Drive};
}  // namespace

DeviceEmulator::DeviceEmulator(Plant& plant, heave::can::Bus& bus, const FaultSpec& faults, std::uint64_t seed) noexcept
    : plant_(plant), bus_(bus), faults_(faults), rng_(splitmix64_hash(seed ^ 0xD1CEull)) {}

bool DeviceEmulator::drop_draw() noexcept {
  if (!(faults_.drop_fraction > 0.0)) return false;
  rng_ = splitmix64_hash(rng_);
  return unit_interval(rng_) < faults_.drop_fraction;
}

void DeviceEmulator::send(Node from, const can_frame& frame) noexcept {
  if (faults_.silent && *faults_.silent == from) return;
  if (drop_draw()) {
    ++stats_.frames_dropped;
    return;
  }
  if (pending_count_ == pending_.size()) flush();
  pending_[pending_count_++] = frame;
}

void DeviceEmulator::flush() noexcept {
  if (pending_count_ == 0) return;
  const std::size_t sent = bus_.send_many(pending_.data(), pending_count_);
  stats_.frames_sent += sent;
  stats_.send_failures += pending_count_ - sent;
  pending_count_ = 0;
}

void DeviceEmulator::boot() noexcept {
  for (Node n : kDevices) send(n, heave::can::encode(heave::can::Heartbeat{n, heave::can::Heartbeat::kBootUp}));
  flush();
}

int DeviceEmulator::poll() noexcept {
  int syncs = 0;
  can_frame frame{};
  // Bounded, so a flooding peer cannot keep the emulator here forever.
  for (int i = 0; i < 4096 && bus_.receive(frame); ++i) {
    const auto before = stats_.syncs;
    handle(frame);
    syncs += int(stats_.syncs - before);
  }
  return syncs;
}

void DeviceEmulator::handle(const can_frame& frame) noexcept {
  heave::can::Sync sync;
  heave::can::DriveCommand cmd;
  if (heave::can::decode(frame, sync)) {
    on_sync(sync.counter);
  } else if (heave::can::decode(frame, cmd)) {
    ++stats_.drive_commands;
    torque_Nm_ = heave::can::lsb_to_torque(cmd.torque_lsb);
    enabled_ = cmd.enable != 0 && !drive_faulted_;
  } else {
    ++stats_.ignored;
  }
  flush();  // a SYNC's four PDOs leave together: one system call on the emulated bus
}

void DeviceEmulator::on_sync(std::uint8_t counter) noexcept {
  ++stats_.syncs;
  check_faults();
  plant_.step_torque(enabled_ && !drive_faulted_ ? torque_Nm_ : 0.0, rig_spec::kTick_s);
  sim_time_s_ += rig_spec::kTick_s;
  send_pdos(counter);
  if (sim_time_s_ + 1e-9 >= next_heartbeat_s_) {
    send_heartbeats();
    next_heartbeat_s_ += kHeartbeatPeriod_s;
  }
}

void DeviceEmulator::check_faults() noexcept {
  const double t = sim_time_s_;
  if (faults_.encoder_jump_at_s >= 0.0 && t >= faults_.encoder_jump_at_s) jump_active_ = true;
  if (faults_.drive_fault_at_s >= 0.0 && t >= faults_.drive_fault_at_s && !drive_faulted_) {
    drive_faulted_ = true;
    enabled_ = false;
    send_emcy(Node::Drive, heave::can::Emergency::kOverCurrent);
  }
  if (faults_.over_range_at_s >= 0.0 && t >= faults_.over_range_at_s && !over_range_reported_) {
    over_range_reported_ = true;
    send_emcy(Node::LoadCell, heave::can::Emergency::kOverRange);
  }
}

void DeviceEmulator::send_emcy(Node node, std::uint16_t code) noexcept {
  heave::can::Emergency e;
  e.node = node;
  e.error_code = code;
  e.error_register = 0x01;  // generic error
  send(node, heave::can::encode(e));
}

void DeviceEmulator::send_pdos(std::uint8_t counter) noexcept {
  const Sensors s = plant_.sense();
  heave::can::LinearEncoderPdo lin;
  lin.counts = s.linear_counts + (jump_active_ ? faults_.encoder_jump_counts : 0);
  lin.counter = counter;
  send(Node::LinearEncoder, heave::can::encode(lin));

  heave::can::RotaryEncoderPdo rot;
  rot.counts = s.rotary_counts;
  rot.counter = counter;
  rot.flags = s.rotary_index_seen ? heave::can::RotaryEncoderPdo::kIndexSeen : 0;
  send(Node::RotaryEncoder, heave::can::encode(rot));

  heave::can::LoadCellPdo lc;
  const bool forced = faults_.over_range_at_s >= 0.0 && sim_time_s_ >= faults_.over_range_at_s;
  const bool over = s.load_cell_over_range || forced;
  lc.raw = forced ? heave::can::kLoadCellAdcFullScale : s.load_cell_raw;
  lc.counter = counter;
  lc.flags = over ? heave::can::LoadCellPdo::kOverRange : 0;
  if (over && !over_range_reported_) {
    over_range_reported_ = true;
    send_emcy(Node::LoadCell, heave::can::Emergency::kOverRange);
  }
  send(Node::LoadCell, heave::can::encode(lc));

  heave::can::DrivePdo drv;
  const double mA = std::round(s.drive_current_A * 1000.0);
  drv.current_mA = static_cast<std::int16_t>(mA > 32767.0 ? 32767.0 : (mA < -32768.0 ? -32768.0 : mA));
  drv.counter = counter;
  drv.status = static_cast<std::uint8_t>((enabled_ && !drive_faulted_ ? heave::can::DrivePdo::kEnabled : 0) |
                                         (drive_faulted_ ? heave::can::DrivePdo::kFault : 0));
  if (std::abs(s.drive_current_A) >= plant_.config().drive_current_limit_A - 1e-9)
    drv.status = static_cast<std::uint8_t>(drv.status | heave::can::DrivePdo::kCurrentLimit);
  drv.fault_code = drive_faulted_ ? kDriveFaultCode : 0;
  send(Node::Drive, heave::can::encode(drv));
}

void DeviceEmulator::send_heartbeats() noexcept {
  for (Node n : kDevices) send(n, heave::can::encode(heave::can::Heartbeat{n, heave::can::Heartbeat::kOperational}));
}

}  // namespace heave::sim
