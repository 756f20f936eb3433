// ControlLaw: the linear feedback law of thesis §3.4 —
//   torque = Kp (z_ref - z) + Kd (z-dot_ref - v_f) + ff_v z-dot_ref + ff_a z-ddot_ref,
// with v_f the measured velocity through a first-order low-pass (thesis: raw velocity made PD chatter),
// then saturated at the torque limit and slew-limited. A non-finite input or result gives 0 N m and
// flags non_finite so the caller disables the drive: NaN never reaches the drive.
#pragma once

#include "heave/rig/config.hpp"

namespace heave::rig {

struct ControlOutput {
  double torque_Nm = 0.0;   // finite, |torque| <= limit, slew-limited
  bool saturated = false;   // the unsaturated command exceeded the torque limit
  bool non_finite = false;  // an input or the result was NaN/Inf; torque is 0
};

class ControlLaw {
 public:
  explicit ControlLaw(const ControlConfig& cfg) noexcept;
  // Restart from a known torque (0 when the drive is enabled) and an unfiltered velocity.
  void reset(double torque_Nm = 0.0, double velocity_mps = 0.0) noexcept;
  ControlOutput update(double z_ref_m, double zdot_ref_mps, double zddot_ref_mps2, double z_m,
                       double zdot_mps) noexcept;
  // Open-loop torque through the same saturation and slew limit (centering's slow turn).
  ControlOutput open_loop(double torque_Nm) noexcept;
  double filtered_velocity_mps() const noexcept { return v_filt_; }
  double last_torque_Nm() const noexcept { return last_; }

 private:
  ControlOutput limit(double raw_Nm) noexcept;
  ControlConfig cfg_;
  double alpha_;  // low-pass coefficient per tick
  double v_filt_ = 0.0;
  double last_ = 0.0;
};

}  // namespace heave::rig
