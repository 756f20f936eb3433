#include "heave/rig/centering_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace heave::rig {

CenteringController::CenteringController(const CenteringConfig& cfg, const CalibrationConfig& cal,
                                         double tick_period_s) noexcept
    : cfg_(cfg), cal_(cal), dt_s_(tick_period_s) {
  // 5 Hz low-pass on each derivative: far above the slow turn (~0.1 Hz), far below quantisation noise.
  const double tau = 1.0 / (2.0 * std::numbers::pi * 5.0);
  filter_alpha_ = dt_s_ / (dt_s_ + tau);
}

void CenteringController::start() noexcept {
  phase_ = Phase::Tare;
  failure_ = FaultRecord{};
  ticks_ = 0;
  tare_n_ = 0;
  tare_sum_ = 0.0;
  have_z_ = false;
  direction_ = 0;
  reversals_ = 0;
  path_m_ = 0.0;
  centre_found_ = false;
  settled_ticks_ = 0;
  zdot_f_ = zddot_f_ = rate_est_radps_ = integral_Nm_ = 0.0;
}

void CenteringController::estimate(const Sample& s) noexcept {
  const double prev = zdot_f_;
  zdot_f_ += filter_alpha_ * (s.zdot_mps - zdot_f_);
  zddot_f_ += filter_alpha_ * ((zdot_f_ - prev) / dt_s_ - zddot_f_);
  const double R = 0.5 * cfg_.stroke_m;
  const double v2 = zdot_f_ * zdot_f_;
  const double w2 = (v2 + std::sqrt(v2 * v2 + 4.0 * R * R * zddot_f_ * zddot_f_)) / (2.0 * R * R);
  rate_est_radps_ = std::sqrt(w2);
}

CenteringController::Output CenteringController::fail(FaultCode code, double value, double limit) noexcept {
  phase_ = Phase::Failed;
  failure_ = FaultRecord{code, value, limit, ticks_, 0};
  return Output{};
}

// Turning points with hysteresis: a maximum is confirmed once z has fallen reversal_hysteresis_m
// below the running maximum (encoder quantisation and noise never fake one).
void CenteringController::rotate_track(double z) noexcept {
  if (!have_z_) {
    have_z_ = true;
    z_prev_ = z;
    z_min_ = z_max_ = run_min_ = run_max_ = z;
    return;
  }
  path_m_ += std::abs(z - z_prev_);
  z_prev_ = z;
  z_min_ = std::min(z_min_, z);
  z_max_ = std::max(z_max_, z);
  run_max_ = std::max(run_max_, z);
  run_min_ = std::min(run_min_, z);
  const double h = cfg_.reversal_hysteresis_m;
  if (direction_ >= 0 && z < run_max_ - h) {
    if (direction_ > 0) ++reversals_;
    direction_ = -1;
    run_min_ = z;
  } else if (direction_ <= 0 && z > run_min_ + h) {
    if (direction_ < 0) ++reversals_;
    direction_ = +1;
    run_max_ = z;
  }
}

// PI loop on the estimated crank rate; the integral is clamped to the torque bound (anti-windup).
double CenteringController::turn_torque() noexcept {
  const double target = cfg_.speed_mps / (0.5 * cfg_.stroke_m);
  const double err = target - rate_est_radps_;
  integral_Nm_ = std::clamp(integral_Nm_ + cfg_.speed_ki_Nm_per_rad * err * dt_s_, -cfg_.torque_Nm, cfg_.torque_Nm);
  return std::clamp(integral_Nm_ + cfg_.speed_kp_Nms_per_rad * err, -cfg_.torque_Nm, cfg_.torque_Nm);
}

CenteringController::Output CenteringController::update(const Sample& s) noexcept {
  if (phase_ == Phase::Idle || phase_ == Phase::Done || phase_ == Phase::Failed) return Output{};
  ++ticks_;
  if (double(ticks_) * dt_s_ > cfg_.timeout_s) {
    if (phase_ == Phase::Tare) return fail(FaultCode::TareNotAtRest, rest_max_ - rest_min_, cal_.tare_rest_tolerance_m);
    return fail(FaultCode::CenteringTimeout, ticks_ * dt_s_, cfg_.timeout_s);
  }
  const bool z_fresh = s.fresh[int(Device::Linear)];
  estimate(s);

  switch (phase_) {
    case Phase::Tare: {
      if (s.fresh[int(Device::LoadCell)] && z_fresh) {
        if (tare_n_ == 0) rest_min_ = rest_max_ = s.z_raw_m;
        rest_min_ = std::min(rest_min_, s.z_raw_m);
        rest_max_ = std::max(rest_max_, s.z_raw_m);
        if (rest_max_ - rest_min_ > cal_.tare_rest_tolerance_m) {
          tare_n_ = 0;  // still moving: start the window again
          tare_sum_ = 0.0;
          return Output{};
        }
        tare_sum_ += s.loadcell_raw;
        if (++tare_n_ >= cal_.tare_samples) {
          tare_counts_ = tare_sum_ / double(tare_n_);
          phase_ = Phase::Rotate;
        }
      }
      return Output{};
    }
    case Phase::Rotate: {
      if (z_fresh) rotate_track(s.z_raw_m);
      const double span = z_max_ - z_min_;
      // A full turn: both turning points seen and the path covered twice the span (4R).
      if (reversals_ >= 2 && path_m_ >= 2.0 * span - 2.0 * cfg_.reversal_hysteresis_m) {
        if (std::abs(span - cfg_.stroke_m) > cfg_.stroke_tolerance_m)
          return fail(FaultCode::StrokeMismatch, span, cfg_.stroke_m);
        centre_found_ = true;
        below_centre_ = false;
        phase_ = Phase::Approach;
      }
      return Output{true, false, turn_torque(), 0.0};
    }
    case Phase::Approach: {
      // Hand over to the servo only on the crossing itself: engaging it far from the centre would
      // slam the yoke there at full torque.
      const double zc = s.z_raw_m - centre_raw_m();
      if (z_fresh && zc >= 0.0 && below_centre_ && s.zdot_mps > 0.0) phase_ = Phase::Servo;
      if (z_fresh) below_centre_ = zc < 0.0;
      return Output{true, phase_ == Phase::Servo, turn_torque(), 0.0};
    }
    case Phase::Servo: {
      const double zc = s.z_raw_m - centre_raw_m();
      const bool still = std::abs(zc) < cfg_.settle_tolerance_m && std::abs(s.zdot_mps) < cfg_.settle_speed_mps;
      settled_ticks_ = still ? settled_ticks_ + 1 : 0;
      if (double(settled_ticks_) * dt_s_ >= cfg_.settle_time_s) phase_ = Phase::Done;
      return Output{true, true, 0.0, 0.0};
    }
    default:
      return Output{};
  }
}

}  // namespace heave::rig
