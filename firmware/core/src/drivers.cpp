#include "heave/rig/drivers.hpp"

#include <cmath>
#include <numbers>

#include "heave/canopen/cia402.hpp"
#include "heave/canopen/cia404_406.hpp"
#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/emcy.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/common/can_frames.hpp"

namespace heave::rig {

namespace co = heave::canopen;
namespace cia402 = heave::canopen::cia402;

namespace {
constexpr std::uint16_t kAlarmPositionError = 0x0001;  // 6503h bit 0
constexpr std::uint8_t kAiOverload =
    co::cia404::ai_status_bits::kPositiveOverload | co::cia404::ai_status_bits::kNegativeOverload;

const DeviceConfig& device_config(const RigConfig& cfg, Device d) noexcept {
  switch (d) {
    case Device::Linear:
      return cfg.devices.linear;
    case Device::Rotary:
      return cfg.devices.rotary;
    case Device::LoadCell:
      return cfg.devices.loadcell;
    case Device::Drive:
      break;
  }
  return cfg.devices.drive;
}
}  // namespace

std::uint8_t device_node(const RigConfig& cfg, Device d) noexcept {
  return static_cast<std::uint8_t>(device_config(cfg, d).node_id);
}

Drivers::Drivers(const RigConfig& cfg) noexcept
    : m_per_count_(cfg.calibration.linear_m_per_count),
      rad_per_count_(2.0 * std::numbers::pi / cfg.calibration.rotary_counts_per_rev),
      N_per_count_(cfg.calibration.loadcell_N_per_count),
      radius_m_(cfg.calibration.effective_radius_m),
      dt_s_(cfg.control.tick_period_s),
      current_A_per_permille_(cfg.devices.rated_current_mA * 1e-6),
      tare_counts_(cfg.calibration.loadcell_tare_counts) {
  for (int i = 0; i < kNumDevices; ++i) {
    const DeviceConfig& d = device_config(cfg, static_cast<Device>(i));
    Fields& f = fields_[i];
    f.node = static_cast<std::uint8_t>(d.node_id);
    const auto where = [&](std::uint16_t index, std::uint8_t sub) {
      for (std::uint8_t k = 0; k < 2; ++k)
        if (const auto at = d.tpdo[k].locate(index, sub)) return Fields::Where{k, *at};
      return Fields::Where{};
    };
    for (std::uint8_t k = 0; k < 2; ++k)
      if (d.tpdo[k].count > 0) f.tpdos = static_cast<std::uint8_t>(f.tpdos | (1u << k));
    dlc_tpdo1_[i] = d.tpdo[0].dlc();
    dlc_tpdo2_[i] = d.tpdo[1].dlc();
    if (i == int(Device::Linear) || i == int(Device::Rotary)) {
      f.value = where(co::cia406::kPositionValue.index, 0);
      f.flags = where(co::cia406::kAlarms.index, 0);
    } else if (i == int(Device::LoadCell)) {
      f.value = where(co::cia404::ai_process_value_i32(1).index, 1);
      f.flags = where(co::cia404::ai_status(1).index, 1);
    } else {
      f.value = where(cia402::kStatusword, 0);
      f.torque = where(cia402::kTorqueActualValue, 0);
      f.current = where(cia402::kCurrentActualValue, 0);
      f.error = where(cia402::kErrorCode, 0);
    }
  }
}

void Drivers::note_heard(Device d, std::int64_t t) noexcept { last_heard_us_[static_cast<int>(d)] = t; }

int Drivers::index_of_node(std::uint8_t node) const noexcept {
  for (int i = 0; i < kNumDevices; ++i)
    if (fields_[i].node == node) return i;
  return -1;
}

bool Drivers::keep_pdo(int device, int pdo, const can_frame& f) noexcept {
  const int dlc = pdo == 0 ? dlc_tpdo1_[device] : dlc_tpdo2_[device];
  if ((fields_[device].tpdos & (1u << pdo)) == 0 || int(f.can_dlc) != dlc) return false;  // CiA 301: too short
  if (!sync_outstanding_) {
    ++events_.stale_pdos;
    return true;
  }
  latest_[device].frame[pdo] = f;
  latest_[device].got = static_cast<std::uint8_t>(latest_[device].got | (1u << pdo));
  return true;
}

void Drivers::on_frame(const can_frame& f, std::int64_t rx_time_us) noexcept {
  if (f.can_id & CAN_ERR_FLAG) {
    can::ErrorFrame e;
    if (can::decode(f, e)) {
      events_.bus_off |= e.bus_off || e.tx_timeout;
      events_.error_passive |= e.error_passive;
      events_.rx_overflow |= e.rx_overflow;
    }
    return;
  }
  const co::CobId id = co::classify(f.can_id);
  const int device = index_of_node(id.node);
  switch (id.function) {
    case co::Function::Tpdo:
      if (device >= 0 && id.pdo <= 2 && keep_pdo(device, id.pdo - 1, f)) return;
      break;
    case co::Function::Heartbeat:
      if (const auto hb = co::parse_heartbeat(f); hb && device >= 0) {
        note_heard(static_cast<Device>(device), rx_time_us);
        nmt_state_[device] = static_cast<std::uint8_t>(hb->state);
        if (hb->state != co::NmtState::Operational) {
          events_.not_operational = true;
          events_.not_operational_node = hb->node;
          events_.not_operational_state = static_cast<std::uint8_t>(hb->state);
        }
        return;
      }
      break;
    case co::Function::Emcy:
      if (const auto em = co::parse_emcy(f); em && device >= 0) {
        if (em->error_code != 0) {
          events_.emergency = true;
          events_.emergency_node = id.node;
          events_.emergency_code = em->error_code;
        }
        return;
      }
      break;
    case co::Function::Nmt:
    case co::Function::Sync:
    case co::Function::Rpdo:
    case co::Function::SdoRx:
      return;  // our own frames echoed by a shared bus
    default:
      break;
  }
  ++events_.unknown_frames;
}

void Drivers::sync_sent() noexcept {
  sync_outstanding_ = true;
  for (auto& l : latest_) l.got = 0;
}

bool Drivers::fresh(int device) const noexcept {
  return sync_outstanding_ && latest_[device].got == fields_[device].tpdos;
}

bool Drivers::all_answered() const noexcept {
  for (int i = 0; i < kNumDevices; ++i)
    if (!fresh(i)) return false;
  return true;
}

std::uint32_t Drivers::read_u(const Latest& l, const Fields::Where& w) noexcept {
  return w.field.bytes == 0 ? 0u : co::field_u32(l.frame[w.pdo], w.field);
}
std::int32_t Drivers::read_i(const Latest& l, const Fields::Where& w) noexcept {
  return w.field.bytes == 0 ? 0 : co::field_i32(l.frame[w.pdo], w.field);
}

Sample Drivers::take() noexcept {
  Sample s = held_;
  s.answer_expected = sync_outstanding_;
  s.dz_m = 0.0;
  s.dangle_rad = 0.0;
  for (int i = 0; i < kNumDevices; ++i) s.fresh[i] = fresh(i);
  ++ticks_since_linear_;
  ++ticks_since_rotary_;

  if (const int i = int(Device::Linear); s.fresh[i]) {
    const std::int32_t counts = read_i(latest_[i], fields_[i].value);
    if (have_linear_) {
      s.dz_m = double(std::int64_t{counts} - last_linear_counts_) * m_per_count_;
      s.zdot_mps = s.dz_m / (ticks_since_linear_ * dt_s_);
    }
    s.z_raw_m = double(counts) * m_per_count_;
    last_linear_counts_ = counts;
    have_linear_ = true;
    ticks_since_linear_ = 0;
    s.linear_signal_error = (read_u(latest_[i], fields_[i].flags) & kAlarmPositionError) != 0;
  }
  s.z_m = s.z_raw_m - centre_counts_ * m_per_count_;

  if (const int i = int(Device::Rotary); s.fresh[i]) {
    const std::int32_t counts = read_i(latest_[i], fields_[i].value);
    if (have_rotary_) {
      // Counts wrap as 32 bits on the wire: the modular difference unwraps them.
      const auto delta = static_cast<std::int32_t>(static_cast<std::uint32_t>(counts) -
                                                   static_cast<std::uint32_t>(last_rotary_counts_));
      rotary_unwrapped_ += delta;
      s.dangle_rad = delta * rad_per_count_;
      s.rate_radps = s.dangle_rad / (ticks_since_rotary_ * dt_s_);
    } else {
      rotary_unwrapped_ = counts;
    }
    s.angle_rad = double(rotary_unwrapped_) * rad_per_count_;
    s.xdot_mps = s.rate_radps * radius_m_;
    last_rotary_counts_ = counts;
    have_rotary_ = true;
    ticks_since_rotary_ = 0;
    s.rotary_signal_error = (read_u(latest_[i], fields_[i].flags) & kAlarmPositionError) != 0;
  }

  if (const int i = int(Device::LoadCell); s.fresh[i]) {
    s.loadcell_raw = read_i(latest_[i], fields_[i].value);
    s.loadcell_over_range = (read_u(latest_[i], fields_[i].flags) & kAiOverload) != 0;
  }
  s.force_N = (double(s.loadcell_raw) - tare_counts_) * N_per_count_;

  if (const int i = int(Device::Drive); s.fresh[i]) {
    const Latest& l = latest_[i];
    s.drive_statusword = static_cast<std::uint16_t>(read_u(l, fields_[i].value));
    s.drive_current_A = double(read_i(l, fields_[i].current)) * current_A_per_permille_;
    s.drive_fault = (s.drive_statusword & cia402::statusword::kFault) != 0;
    s.drive_enabled = cia402::decode(s.drive_statusword) == cia402::State::OperationEnabled;
    s.drive_fault_code = static_cast<std::uint16_t>(read_u(l, fields_[i].error));
  }

  s.all_fresh = s.fresh[0] && s.fresh[1] && s.fresh[2] && s.fresh[3];
  held_ = s;
  sync_outstanding_ = false;
  for (auto& l : latest_) l.got = 0;
  return s;
}

std::int16_t torque_to_permille(double torque_Nm, std::int32_t rated_torque_mNm) noexcept {
  if (!std::isfinite(torque_Nm) || rated_torque_mNm <= 0) return 0;
  const double pm = std::round(torque_Nm * 1e6 / double(rated_torque_mNm));
  return static_cast<std::int16_t>(pm > 32767.0 ? 32767.0 : (pm < -32768.0 ? -32768.0 : pm));
}

DriveRpdoLayout DriveRpdoLayout::of(const RigConfig& cfg) noexcept {
  const DeviceConfig& d = cfg.devices.drive;
  DriveRpdoLayout l;
  l.can_id = co::rpdo_id(1, static_cast<std::uint8_t>(d.node_id));
  const int dlc = d.rpdo.dlc();
  l.dlc = static_cast<std::uint8_t>(dlc < 0 ? 0 : dlc);
  l.controlword = d.rpdo.locate(cia402::kControlword, 0);
  l.target_torque = d.rpdo.locate(cia402::kTargetTorque, 0);
  l.rated_torque_mNm = cfg.devices.rated_torque_mNm;
  return l;
}

can_frame encode_drive_rpdo(const DriveRpdoLayout& l, std::uint16_t controlword, double torque_Nm) noexcept {
  can_frame f{};
  f.can_id = l.can_id;
  f.can_dlc = l.dlc;
  if (l.controlword) co::put_field(f, *l.controlword, controlword);
  if (l.target_torque)
    co::put_field(f, *l.target_torque, static_cast<std::uint16_t>(torque_to_permille(torque_Nm, l.rated_torque_mNm)));
  return f;
}

}  // namespace heave::rig
