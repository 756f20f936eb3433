#include "heave/rig/safety.hpp"

#include <cmath>

#include "heave/common/can_frames.hpp"

namespace heave::rig {

namespace {
FaultRecord make(FaultCode c, double value, double limit, std::int64_t tick, std::int32_t detail = 0) noexcept {
  return FaultRecord{c, value, limit, tick, detail};
}
}  // namespace

Safety::Safety(const RigConfig& cfg) noexcept : cfg_(cfg.safety), dt_s_(cfg.control.tick_period_s) {}

void Safety::arm(std::int64_t now_us) noexcept {
  armed_us_ = now_us;
  lost_in_row_ = 0;
  saturated_ticks_ = 0;
  prev_fresh_ = {};
}

FaultRecord Safety::non_finite(double value, std::int64_t tick) noexcept {
  return make(FaultCode::NonFinite, value, 0.0, tick);
}

FaultRecord Safety::sensors(const Sample& s, const Drivers& drv, std::int64_t tick) noexcept {
  const bool lin = s.fresh[int(Device::Linear)], rot = s.fresh[int(Device::Rotary)];
  if (s.answer_expected && contact_) {
    lost_in_row_ = s.all_fresh ? 0 : lost_in_row_ + 1;
    if (!s.all_fresh) ++lost_total_;
    if (lost_in_row_ >= cfg_.lost_samples_limit)
      return make(FaultCode::SensorTimeout, lost_in_row_, cfg_.lost_samples_limit, tick);
  }
  for (double v : {s.z_m, s.zdot_mps, s.angle_rad, s.rate_radps, s.force_N}) {
    if (!std::isfinite(v)) return make(FaultCode::NonFinite, v, 0.0, tick);
  }
  if (s.linear_signal_error || s.rotary_signal_error)
    return make(FaultCode::EncoderSignal, 1.0, 0.0, tick,
                drv.node(s.linear_signal_error ? Device::Linear : Device::Rotary));
  // A jump is judged only between two consecutive fresh samples (a gap legitimately moves more).
  if (lin && prev_fresh_[int(Device::Linear)] && std::abs(s.dz_m) > cfg_.linear_jump_m)
    return make(FaultCode::LinearEncoderJump, std::abs(s.dz_m), cfg_.linear_jump_m, tick);
  if (rot && prev_fresh_[int(Device::Rotary)] && std::abs(s.dangle_rad) > cfg_.rotary_jump_rad)
    return make(FaultCode::RotaryEncoderJump, std::abs(s.dangle_rad), cfg_.rotary_jump_rad, tick);
  for (int i = 0; i < kNumDevices; ++i) prev_fresh_[i] = s.fresh[i];
  if (s.loadcell_over_range)
    return make(FaultCode::LoadCellOverRange, double(s.loadcell_raw), heave::can::kLoadCellAdcFullScale, tick);
  if (std::abs(s.force_N) > cfg_.loadcell_limit_N)
    return make(FaultCode::LoadCellOverRange, std::abs(s.force_N), cfg_.loadcell_limit_N, tick);
  if (s.drive_fault && !drive_resetting_)
    return make(FaultCode::DriveFault, s.drive_fault_code, 0.0, tick, s.drive_fault_code);
  return FaultRecord{};
}

FaultRecord Safety::bus(BusEvents& ev, const Drivers& drv, const SafetyContext& ctx) noexcept {
  const std::int64_t tick = ctx.tick;
  if (ev.bus_off) {
    ev.bus_off = false;
    return make(FaultCode::CanBusOff, 1.0, 0.0, tick);
  }
  if (ev.emergency) {
    ev.emergency = false;
    return make(FaultCode::DriveEmergency, ev.emergency_code, 0.0, tick, ev.emergency_node);
  }
  if (ev.not_operational) {
    ev.not_operational = false;
    return make(FaultCode::DeviceNotOperational, ev.not_operational_state, 0x05 /* operational */, tick,
                ev.not_operational_node);
  }
  const double timeout_us = cfg_.heartbeat_timeout_s * 1e6;
  for (int i = 0; i < kNumDevices && ctx.contact; ++i) {
    const std::int64_t heard = drv.last_heard_us(static_cast<Device>(i));
    const std::int64_t since = ctx.now_us - (heard > armed_us_ ? heard : armed_us_);
    if (double(since) > timeout_us)
      return make(FaultCode::HeartbeatLost, since * 1e-6, cfg_.heartbeat_timeout_s, tick,
                  int(drv.node(static_cast<Device>(i))));
  }
  if (ev.rx_overflow) {
    ev.rx_overflow = false;
    return make(FaultCode::CanRxOverflow, 1.0, 0.0, tick);
  }
  if (ev.error_passive) {
    ev.error_passive = false;
    return make(FaultCode::CanErrorPassive, 1.0, 0.0, tick);
  }
  return FaultRecord{};
}

FaultRecord Safety::check(const Sample& s, BusEvents& ev, const Drivers& drv, const SafetyContext& ctx) noexcept {
  contact_ = ctx.contact;
  drive_resetting_ = ctx.drive_resetting;
  if (FaultRecord f = bus(ev, drv, ctx); f.code != FaultCode::None) return f;
  if (FaultRecord f = sensors(s, drv, ctx.tick); f.code != FaultCode::None) return f;
  if (ctx.centred && std::abs(s.z_m) > cfg_.travel_limit_m)
    return make(FaultCode::TravelLimit, std::abs(s.z_m), cfg_.travel_limit_m, ctx.tick);
  if (ctx.drive_active && std::abs(s.zdot_mps) > cfg_.speed_limit_mps)
    return make(FaultCode::SpeedLimit, std::abs(s.zdot_mps), cfg_.speed_limit_mps, ctx.tick);
  saturated_ticks_ = (ctx.drive_active && ctx.saturated) ? saturated_ticks_ + 1 : 0;
  // In whole ticks: ticks * dt in x87 excess precision (i686) exceeds the limit one tick early.
  if (saturated_ticks_ > std::llround(cfg_.saturation_max_s / dt_s_))
    return make(FaultCode::SaturationTooLong, saturated_ticks_ * dt_s_, cfg_.saturation_max_s, ctx.tick);
  if (ctx.running && double(ctx.now_us - ctx.last_host_us) > cfg_.host_watchdog_s * 1e6)
    return make(FaultCode::HostWatchdog, (ctx.now_us - ctx.last_host_us) * 1e-6, cfg_.host_watchdog_s, ctx.tick);
  return FaultRecord{};
}

}  // namespace heave::rig
