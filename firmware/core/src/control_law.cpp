#include "heave/rig/control_law.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace heave::rig {

ControlLaw::ControlLaw(const ControlConfig& cfg) noexcept : cfg_(cfg) {
  // Discrete first-order low-pass: alpha = dt / (dt + 1/(2 pi fc)).
  const double tau = 1.0 / (2.0 * std::numbers::pi * cfg.kd_filter_hz);
  alpha_ = cfg.tick_period_s / (cfg.tick_period_s + tau);
}

void ControlLaw::reset(double torque_Nm, double velocity_mps) noexcept {
  last_ = std::isfinite(torque_Nm) ? std::clamp(torque_Nm, -cfg_.torque_limit_Nm, cfg_.torque_limit_Nm) : 0.0;
  v_filt_ = std::isfinite(velocity_mps) ? velocity_mps : 0.0;
}

ControlOutput ControlLaw::limit(double raw_Nm) noexcept {
  ControlOutput out;
  if (!std::isfinite(raw_Nm)) {
    out.non_finite = true;
    last_ = 0.0;
    return out;
  }
  out.saturated = std::abs(raw_Nm) > cfg_.torque_limit_Nm;
  double t = std::clamp(raw_Nm, -cfg_.torque_limit_Nm, cfg_.torque_limit_Nm);
  const double step = cfg_.torque_rate_limit_Nm_per_s * cfg_.tick_period_s;
  t = std::clamp(t, last_ - step, last_ + step);
  last_ = t;
  out.torque_Nm = t;
  return out;
}

ControlOutput ControlLaw::update(double z_ref_m, double zdot_ref_mps, double zddot_ref_mps2, double z_m,
                                 double zdot_mps) noexcept {
  if (!std::isfinite(zdot_mps) || !std::isfinite(z_m)) {
    v_filt_ = 0.0;
    return limit(NAN);
  }
  v_filt_ += alpha_ * (zdot_mps - v_filt_);
  const double raw = cfg_.kp_Nm_per_m * (z_ref_m - z_m) + cfg_.kd_Nms_per_m * (zdot_ref_mps - v_filt_) +
                     cfg_.ff_Nm_per_mps * zdot_ref_mps + cfg_.ff_Nm_per_mps2 * zddot_ref_mps2;
  return limit(raw);
}

ControlOutput ControlLaw::open_loop(double torque_Nm) noexcept { return limit(torque_Nm); }

}  // namespace heave::rig
