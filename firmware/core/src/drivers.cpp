#include "heave/rig/drivers.hpp"

#include <cmath>
#include <numbers>

namespace heave::rig {

namespace can = heave::can;

can::Node device_node(Device d) noexcept {
  switch (d) {
    case Device::Linear:
      return can::Node::LinearEncoder;
    case Device::Rotary:
      return can::Node::RotaryEncoder;
    case Device::LoadCell:
      return can::Node::LoadCell;
    case Device::Drive:
      return can::Node::Drive;
  }
  return can::Node::Rig;
}

namespace {
int index_of_node(std::uint32_t node) noexcept {
  for (int i = 0; i < kNumDevices; ++i) {
    if (static_cast<std::uint32_t>(device_node(static_cast<Device>(i))) == node) return i;
  }
  return -1;
}
}  // namespace

Drivers::Drivers(const RigConfig& cfg) noexcept
    : m_per_count_(cfg.calibration.linear_m_per_count),
      rad_per_count_(2.0 * std::numbers::pi / cfg.calibration.rotary_counts_per_rev),
      N_per_count_(cfg.calibration.loadcell_N_per_count),
      radius_m_(cfg.calibration.effective_radius_m),
      dt_s_(cfg.control.tick_period_s),
      tare_counts_(cfg.calibration.loadcell_tare_counts) {}

void Drivers::note_heard(Device d, std::int64_t t) noexcept { last_heard_us_[static_cast<int>(d)] = t; }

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
  // PDOs: only an answer to the outstanding SYNC is kept; anything else is stale.
  auto keep = [&](Device d, std::int32_t value, std::uint8_t counter, std::uint8_t flags, std::uint16_t extra) {
    note_heard(d, rx_time_us);
    if (!sync_outstanding_ || counter != expected_) {
      ++events_.stale_pdos;
      return;
    }
    latest_[static_cast<int>(d)] = Latest{value, counter, flags, extra, true};
  };
  const canid_t id = f.can_id & CAN_SFF_MASK;
  if (id == can::pdo_id(can::Node::LinearEncoder)) {
    can::LinearEncoderPdo p;
    if (can::decode(f, p)) return keep(Device::Linear, p.counts, p.counter, p.status, 0);
  } else if (id == can::pdo_id(can::Node::RotaryEncoder)) {
    can::RotaryEncoderPdo p;
    if (can::decode(f, p)) return keep(Device::Rotary, p.counts, p.counter, p.flags, 0);
  } else if (id == can::pdo_id(can::Node::LoadCell)) {
    can::LoadCellPdo p;
    if (can::decode(f, p)) return keep(Device::LoadCell, p.raw, p.counter, p.flags, 0);
  } else if (id == can::pdo_id(can::Node::Drive)) {
    can::DrivePdo p;
    if (can::decode(f, p)) return keep(Device::Drive, p.current_mA, p.counter, p.status, p.fault_code);
  } else if (id >= 0x700 && id <= 0x77F) {
    can::Heartbeat hb;
    if (can::decode(f, hb)) {
      const int i = index_of_node(static_cast<std::uint32_t>(hb.node));
      if (i < 0) return;  // our own or a foreign node
      note_heard(static_cast<Device>(i), rx_time_us);
      if (hb.state == can::Heartbeat::kStopped) {
        events_.not_operational = true;
        events_.not_operational_node = static_cast<std::uint8_t>(hb.node);
        events_.not_operational_state = hb.state;
      }
      return;
    }
  } else if (id > can::kSyncId && id <= 0x0FF) {
    can::Emergency em;
    if (can::decode(f, em)) {
      if (em.error_code != can::Emergency::kNoError && em.node != can::Node::Rig) {
        events_.emergency = true;
        events_.emergency_node = static_cast<std::uint8_t>(em.node);
        events_.emergency_code = em.error_code;
      }
      return;
    }
  } else if (id == can::kSyncId || id == can::kDriveCommandId) {
    return;  // our own frames echoed by a shared bus
  }
  ++events_.unknown_frames;
}

void Drivers::sync_sent(std::uint8_t counter) noexcept {
  expected_ = counter;
  sync_outstanding_ = true;
  for (auto& l : latest_) l.valid = false;
}

bool Drivers::all_answered() const noexcept {
  if (!sync_outstanding_) return false;
  for (const auto& l : latest_) {
    if (!l.valid) return false;
  }
  return true;
}

Sample Drivers::take() noexcept {
  Sample s = held_;
  s.answer_expected = sync_outstanding_;
  s.dz_m = 0.0;
  s.dangle_rad = 0.0;
  for (int i = 0; i < kNumDevices; ++i) s.fresh[i] = sync_outstanding_ && latest_[i].valid;
  ++ticks_since_linear_;
  ++ticks_since_rotary_;

  if (const Latest& l = latest_[int(Device::Linear)]; s.fresh[int(Device::Linear)]) {
    if (have_linear_) {
      s.dz_m = double(std::int64_t{l.value} - last_linear_counts_) * m_per_count_;
      s.zdot_mps = s.dz_m / (ticks_since_linear_ * dt_s_);
    }
    s.z_raw_m = double(l.value) * m_per_count_;
    last_linear_counts_ = l.value;
    have_linear_ = true;
    ticks_since_linear_ = 0;
    s.linear_signal_error = (l.flags & can::LinearEncoderPdo::kSignalError) != 0;
  }
  s.z_m = s.z_raw_m - centre_counts_ * m_per_count_;

  if (const Latest& r = latest_[int(Device::Rotary)]; s.fresh[int(Device::Rotary)]) {
    if (have_rotary_) {
      // Counts wrap as int32 on the wire: the modular difference unwraps them.
      const auto delta = static_cast<std::int32_t>(static_cast<std::uint32_t>(r.value) -
                                                   static_cast<std::uint32_t>(last_rotary_counts_));
      rotary_unwrapped_ += delta;
      s.dangle_rad = delta * rad_per_count_;
      s.rate_radps = s.dangle_rad / (ticks_since_rotary_ * dt_s_);
    } else {
      rotary_unwrapped_ = r.value;
    }
    s.angle_rad = double(rotary_unwrapped_) * rad_per_count_;
    s.xdot_mps = s.rate_radps * radius_m_;
    last_rotary_counts_ = r.value;
    have_rotary_ = true;
    ticks_since_rotary_ = 0;
    s.rotary_signal_error = (r.flags & can::RotaryEncoderPdo::kSignalError) != 0;
  }

  if (const Latest& c = latest_[int(Device::LoadCell)]; s.fresh[int(Device::LoadCell)]) {
    s.loadcell_raw = c.value;
    s.loadcell_over_range = (c.flags & can::LoadCellPdo::kOverRange) != 0;
  }
  s.force_N = (double(s.loadcell_raw) - tare_counts_) * N_per_count_;

  if (const Latest& d = latest_[int(Device::Drive)]; s.fresh[int(Device::Drive)]) {
    s.drive_current_A = double(static_cast<std::int16_t>(d.value)) * can::kCurrentLsbA;
    s.drive_fault = (d.flags & can::DrivePdo::kFault) != 0;
    s.drive_enabled = (d.flags & can::DrivePdo::kEnabled) != 0;
    s.drive_fault_code = d.extra;
  }

  s.all_fresh = s.fresh[0] && s.fresh[1] && s.fresh[2] && s.fresh[3];
  held_ = s;
  sync_outstanding_ = false;
  for (auto& l : latest_) l.valid = false;
  return s;
}

can_frame encode_drive_command(double torque_Nm, bool enable, std::uint8_t counter) noexcept {
  can::DriveCommand c;
  const bool ok = std::isfinite(torque_Nm);
  c.torque_lsb = ok ? can::torque_to_lsb(torque_Nm) : std::int16_t{0};
  c.enable = (enable && ok) ? 1 : 0;
  c.counter = counter;
  return can::encode(c);
}

}  // namespace heave::rig
