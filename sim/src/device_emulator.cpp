// The four CANopen devices on a Plant, in lockstep with the rig's SYNC (see the header's contract).
#include "heave/sim/device_emulator.hpp"

#include <cmath>

#include "heave/canopen/cia402.hpp"
#include "heave/canopen/cia404_406.hpp"
#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/emcy.hpp"
#include "heave/common/splitmix64.hpp"

namespace heave::sim {

using heave::can::Node;
namespace co = heave::canopen;
namespace cia402 = heave::canopen::cia402;

namespace {
constexpr std::uint32_t kVendor = 0x48454156;          // "HEAV" (docs/can.md, the node table)
constexpr std::uint16_t kDriveFaultCode = 0x2310;      // the drive's own code for the injected fault
constexpr std::uint32_t kAbortHardware = 0x08000020;   // "data cannot be transferred or stored"
constexpr std::uint32_t kLinearStep_nm = 1000;         // 6501h of the linear encoder
constexpr std::int32_t kMotorIncrementsPerRev = 5000;  // the drive's own encoder
constexpr Node kNodes[] = {Node::LinearEncoder, Node::RotaryEncoder, Node::LoadCell, Node::Drive};

co::PdoMap map_of(std::initializer_list<co::PdoEntry> entries) {
  co::PdoMap m;
  for (const co::PdoEntry& e : entries) m.push(e);
  return m;
}

std::int16_t permille(double value, double rated) {
  const double pm = std::round(value / rated * 1000.0);
  return static_cast<std::int16_t>(pm > 32767.0 ? 32767.0 : (pm < -32768.0 ? -32768.0 : pm));
}
}  // namespace

// The devices' object storage (the dictionaries point into it, so it never moves).
struct DeviceEmulator::Devices {
  Devices()
      : linear(1, {0x00030196, kVendor, 1, 0x00010000, 1}),
        rotary(2, {0x00020196, kVendor, 2, 0x00010000, 2}),
        loadcell(3, {0x00000194, kVendor, 3, 0x00010000, 3}),
        drive(4, {0x00020192, kVendor, 4, 0x00010000, 4}) {
    using co::Access;
    using co::od_entry;
    for (co::Slave* enc : {&linear, &rotary}) {
      Encoder& e = enc == &linear ? lin : rot;
      enc->add(od_entry(0x6004, 0, Access::ReadOnly, e.position));
      enc->add(od_entry(0x6501, 0, Access::ReadOnly, e.resolution));
      enc->add(od_entry(0x6503, 0, Access::ReadOnly, e.alarms));
      enc->set_default_tpdo(1, map_of({{0x6004, 0, 32}, {0x6503, 0, 16}}), true);
      enc->set_default_heartbeat_ms(100);
    }
    lin.resolution = kLinearStep_nm;
    rot.resolution = static_cast<std::uint32_t>(rig_spec::kRotaryCountsPerRev);
    loadcell.add(od_entry(0x9130, 0, Access::ReadOnly, ai_channels));
    loadcell.add(od_entry(0x9130, 1, Access::ReadOnly, ai_value));
    loadcell.add(od_entry(0x6150, 0, Access::ReadOnly, ai_channels));
    loadcell.add(od_entry(0x6150, 1, Access::ReadOnly, ai_status));
    loadcell.set_default_tpdo(1, map_of({{0x9130, 1, 32}, {0x6150, 1, 8}}), true);
    loadcell.set_default_heartbeat_ms(100);
    drive.add(od_entry(cia402::kErrorCode, 0, Access::ReadOnly, error_code));
    drive.add(od_entry(cia402::kControlword, 0, Access::ReadWrite, controlword));
    drive.add(od_entry(cia402::kStatusword, 0, Access::ReadOnly, statusword));
    drive.add(od_entry(cia402::kModesOfOperation, 0, Access::ReadWrite, mode));
    drive.add(od_entry(cia402::kModesOfOperationDisplay, 0, Access::ReadOnly, mode_display));
    drive.add(od_entry(cia402::kPositionActualValue, 0, Access::ReadOnly, position_actual));
    drive.add(od_entry(cia402::kVelocityActualValue, 0, Access::ReadOnly, velocity_actual));
    drive.add(od_entry(cia402::kTargetTorque, 0, Access::ReadWrite, target_torque));
    drive.add(od_entry(0x6075, 0, Access::ReadWrite, rated_current_mA));
    drive.add(od_entry(cia402::kRatedTorque, 0, Access::ReadWrite, rated_torque_mNm));
    drive.add(od_entry(cia402::kTorqueActualValue, 0, Access::ReadOnly, torque_actual));
    drive.add(od_entry(cia402::kCurrentActualValue, 0, Access::ReadOnly, current_actual));
    drive.set_default_tpdo(1, map_of({{0x6041, 0, 16}, {0x6077, 0, 16}, {0x6078, 0, 16}, {0x603F, 0, 16}}), true);
    drive.set_default_tpdo(2, map_of({{0x6064, 0, 32}, {0x606C, 0, 32}}), false);
    drive.set_default_rpdo(map_of({{0x6040, 0, 16}, {0x6071, 0, 16}}), true);
    drive.set_default_heartbeat_ms(100);
    drive.on_application_download(&Devices::check_drive_download, this);
  }
  // Only cyclic synchronous torque is emulated; rated values must be positive.
  static std::uint32_t check_drive_download(void* self, const co::OdEntry& e) noexcept {
    auto* d = static_cast<Devices*>(self);
    if (e.index == cia402::kModesOfOperation) {
      if (d->mode != static_cast<std::int8_t>(cia402::Mode::CyclicSynchronousTorque)) return co::sdo_abort::kValueRange;
      d->mode_display = d->mode;  // the mode is taken at once (6061h follows)
    } else if ((e.index == 0x6075 && d->rated_current_mA == 0) ||
               (e.index == cia402::kRatedTorque && d->rated_torque_mNm == 0)) {
      return co::sdo_abort::kValueRange;
    }
    return 0;
  }
  co::Slave& of(Node n) noexcept {
    switch (n) {
      case Node::LinearEncoder:
        return linear;
      case Node::RotaryEncoder:
        return rotary;
      case Node::LoadCell:
        return loadcell;
      default:
        return drive;
    }
  }
  struct Encoder {
    std::uint32_t position = 0, resolution = 0;
    std::uint16_t alarms = 0;
  } lin, rot;
  std::uint8_t ai_channels = 1, ai_status = 0;
  std::int32_t ai_value = 0;
  std::uint16_t error_code = 0, controlword = 0, statusword = 0;
  std::int8_t mode = 0, mode_display = 0;
  std::int32_t position_actual = 0, velocity_actual = 0;
  std::int16_t target_torque = 0, torque_actual = 0, current_actual = 0;
  std::uint32_t rated_current_mA = 1000, rated_torque_mNm = 100;
  co::Slave linear, rotary, loadcell, drive;
  cia402::DeviceStateMachine power;
};

DeviceEmulator::DeviceEmulator(Plant& plant, heave::can::Bus& bus, const FaultSpec& faults, std::uint64_t seed) noexcept
    : plant_(plant),
      bus_(bus),
      faults_(faults),
      rng_(splitmix64_hash(seed ^ 0xD1CEull)),
      dev_(std::make_unique<Devices>()) {
  if (faults_.sdo_abort_node)
    dev_->of(*faults_.sdo_abort_node).refuse_sdo(faults_.sdo_abort_index, faults_.sdo_abort_subindex, kAbortHardware);
}

DeviceEmulator::~DeviceEmulator() = default;

bool DeviceEmulator::drive_enabled() const noexcept { return dev_->power.state() == cia402::State::OperationEnabled; }
bool DeviceEmulator::drive_faulted() const noexcept {
  return dev_->power.state() == cia402::State::Fault || dev_->power.state() == cia402::State::FaultReactionActive;
}
co::NmtState DeviceEmulator::nmt_state(Node n) const noexcept { return dev_->of(n).state(); }
std::int64_t DeviceEmulator::now_us() const noexcept { return std::llround(sim_time_s_ * 1e6); }

bool DeviceEmulator::drop_draw() noexcept {
  if (!(faults_.drop_fraction > 0.0)) return false;
  rng_ = splitmix64_hash(rng_);
  return unit_interval(rng_) < faults_.drop_fraction;
}

void DeviceEmulator::send(Node from, const can_frame& frame) noexcept {
  if (faults_.silent && *faults_.silent == from) return;
  // The drop fault loses process data only: a lost SDO answer would be a different fault.
  const co::Function fn = co::classify(frame.can_id).function;
  if (fn == co::Function::Tpdo && drop_draw()) {
    ++stats_.frames_dropped;
    return;
  }
  if (pending_count_ == pending_.size()) flush();
  pending_[pending_count_++] = frame;
}

void DeviceEmulator::send_all(Node from, const co::SlaveOutbox& out) noexcept {
  for (std::size_t i = 0; i < out.count; ++i) send(from, out.frames[i]);
}

void DeviceEmulator::flush() noexcept {
  if (pending_count_ == 0) return;
  const std::size_t sent = bus_.send_many(pending_.data(), pending_count_);
  stats_.frames_sent += sent;
  stats_.send_failures += pending_count_ - sent;
  pending_count_ = 0;
}

void DeviceEmulator::boot() noexcept {
  dev_->power.boot();
  dev_->statusword = dev_->power.statusword();
  for (Node n : kNodes) {
    co::SlaveOutbox out;
    dev_->of(n).power_on(now_us(), out);
    send_all(n, out);
  }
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
  if (co::parse_sync(frame)) {
    on_sync();
  } else {
    bool taken = false;
    for (Node n : kNodes) {
      co::Slave& s = dev_->of(n);
      const std::uint32_t before = s.rpdo_count();
      co::SlaveOutbox out;
      s.on_frame(frame, now_us(), out);
      send_all(n, out);
      if (s.rpdo_count() != before) ++stats_.drive_commands;
      taken = taken || out.count > 0 || s.rpdo_count() != before;
    }
    if (!taken && co::classify(frame.can_id).function != co::Function::Nmt) ++stats_.ignored;
  }
  flush();  // a SYNC's PDOs leave together: one system call on the emulated bus
}

void DeviceEmulator::on_sync() noexcept {
  ++stats_.syncs;
  check_faults();
  Devices& d = *dev_;
  if (d.drive.state() == co::NmtState::Operational) d.power.apply(d.controlword);
  const bool torque_on = d.power.state() == cia402::State::OperationEnabled &&
                         d.mode == static_cast<std::int8_t>(cia402::Mode::CyclicSynchronousTorque);
  torque_Nm_ = double(d.target_torque) * double(d.rated_torque_mNm) * 1e-6;
  plant_.step_torque(torque_on ? torque_Nm_ : 0.0, rig_spec::kTick_s);
  sim_time_s_ += rig_spec::kTick_s;
  update_objects();
  for (Node n : kNodes) {
    co::SlaveOutbox out;
    dev_->of(n).on_sync(out);
    dev_->of(n).poll(now_us(), out);
    send_all(n, out);
  }
}

void DeviceEmulator::check_faults() noexcept {
  const double t = sim_time_s_;
  Devices& d = *dev_;
  if (faults_.encoder_jump_at_s >= 0.0 && t >= faults_.encoder_jump_at_s) jump_active_ = true;
  if (faults_.drive_fault_at_s >= 0.0 && t >= faults_.drive_fault_at_s && !drive_fault_sent_) {
    drive_fault_sent_ = true;
    d.power.fault(kDriveFaultCode);  // the cause stays: resets are refused
    d.error_code = kDriveFaultCode;
    send_emcy(Node::Drive, heave::can::Emergency::kOverCurrent);
  } else if (d.power.state() == cia402::State::FaultReactionActive) {
    d.power.fault_reaction_done();  // the power stage is off one tick after the fault
  }
  if (faults_.drive_disable_at_s >= 0.0 && t >= faults_.drive_disable_at_s && !drive_disable_done_) {
    drive_disable_done_ = true;
    d.power.apply(cia402::controlword::kDisableVoltage);  // as if its enable input dropped
    d.controlword = cia402::controlword::kDisableVoltage;
  }
  if (faults_.heartbeat_stop_node && t >= faults_.heartbeat_stop_at_s)
    d.of(*faults_.heartbeat_stop_node).stop_heartbeat();
  if (faults_.emcy_node && faults_.emcy_at_s >= 0.0 && t >= faults_.emcy_at_s && !emcy_sent_) {
    emcy_sent_ = true;
    send_emcy(*faults_.emcy_node, faults_.emcy_code);
  }
  if (faults_.over_range_at_s >= 0.0 && t >= faults_.over_range_at_s && !over_range_reported_) {
    over_range_reported_ = true;
    send_emcy(Node::LoadCell, heave::can::Emergency::kOverRange);
  }
}

void DeviceEmulator::send_emcy(Node node, std::uint16_t code) noexcept {
  co::Emcy e;
  e.node = static_cast<std::uint8_t>(node);
  e.error_code = code;
  e.error_register = co::error_register::kGeneric;
  send(node, co::make_emcy(e));
}

void DeviceEmulator::update_objects() noexcept {
  Devices& d = *dev_;
  const Sensors s = plant_.sense();
  d.lin.position = static_cast<std::uint32_t>(s.linear_counts + (jump_active_ ? faults_.encoder_jump_counts : 0));
  d.rot.position = static_cast<std::uint32_t>(s.rotary_counts);
  const bool forced = faults_.over_range_at_s >= 0.0 && sim_time_s_ >= faults_.over_range_at_s;
  const bool over = s.load_cell_over_range || forced;
  d.ai_value = forced ? heave::can::kLoadCellAdcFullScale : s.load_cell_raw;
  d.ai_status = over ? co::cia404::ai_status_bits::kPositiveOverload : 0;
  if (over && !over_range_reported_) {
    over_range_reported_ = true;
    send_emcy(Node::LoadCell, heave::can::Emergency::kOverRange);
  }
  const Truth& t = plant_.truth();
  const double G = plant_.config().gear_ratio;
  const double turns = t.crank_angle_rad * G / (2.0 * 3.14159265358979323846);
  d.position_actual = static_cast<std::int32_t>(std::llround(std::fmod(turns, 4.0e5) * kMotorIncrementsPerRev));
  d.velocity_actual = static_cast<std::int32_t>(
      std::llround(t.crank_rate_radps * G / (2.0 * 3.14159265358979323846) * kMotorIncrementsPerRev));
  d.torque_actual = permille(t.motor_torque_Nm * 1000.0, double(d.rated_torque_mNm));
  d.current_actual = permille(s.drive_current_A * 1000.0, double(d.rated_current_mA));
  d.statusword = d.power.statusword();
  if (std::abs(s.drive_current_A) >= plant_.config().drive_current_limit_A - 1e-9)
    d.statusword = static_cast<std::uint16_t>(d.statusword | cia402::statusword::kInternalLimitActive);
  d.mode_display = d.mode;
  d.error_code = d.power.state() == cia402::State::Fault || d.power.state() == cia402::State::FaultReactionActive
                     ? d.power.error_code()
                     : 0;
}

}  // namespace heave::sim
