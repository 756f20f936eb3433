// CenteringController (thesis §3.4): at the start of every run, find the yoke's span and centre it.
// The linear encoder is incremental, so the rig does not know where the crank is: z = R sin(phi)
// only shows the span 2R over a full turn.
//   Tare     drive off: average the load cell over tare_samples in a row during which z stays within
//            tare_rest_tolerance_m ("at rest"; motion restarts the window; never at rest -> fault).
//   Rotate   slow PI loop on the crank rate (bounded torque): one full crank turn, i.e. two turning
//            points of z and a path of 2 x span (4R); record min/max. span vs stroke beyond
//            tolerance -> fault. The crank rate is estimated from z alone, without knowing the
//            centre: for a steady turn z-dot = R w cos(phi), z-ddot = -R w^2 sin(phi), so
//            w^2 = (z-dot^2 + sqrt(z-dot^4 + 4 R^2 z-ddot^2)) / (2 R^2), R = stroke_m / 2. Unlike
//            |z-dot|, this does not read as "stopped" at the dead points (a loop on |z-dot| whips
//            the crank through them: 7x the target speed in the tests).
//   Approach keep turning until z rises through the middle: with positive torque raising z there,
//            the crank sits on the branch where the P law is stable (on the other, dz/dphi < 0).
//   Servo    hold z = centre with the control law until centred and at rest for settle_time_s.
// Pure logic: the caller applies the output and the drivers' centre.
#pragma once

#include <cstdint>

#include "heave/rig/config.hpp"
#include "heave/rig/drivers.hpp"
#include "heave/rig/faults.hpp"

namespace heave::rig {

class CenteringController {
 public:
  enum class Phase : std::uint8_t { Idle, Tare, Rotate, Approach, Servo, Done, Failed };

  struct Output {
    bool enable = false;     // drive power stage on
    bool servo = false;      // true: track z_ref_m (centred) with the control law
    double torque_Nm = 0.0;  // open-loop torque when !servo
    double z_ref_m = 0.0;    // reference relative to the found centre when servo
  };

  CenteringController(const CenteringConfig& cfg, const CalibrationConfig& cal, double tick_period_s) noexcept;

  void start() noexcept;
  void abort() noexcept { phase_ = Phase::Idle; }
  // One tick with the sample the loop took (z_raw_m; z_m is only meaningful after Done).
  Output update(const Sample& s) noexcept;

  Phase phase() const noexcept { return phase_; }
  bool done() const noexcept { return phase_ == Phase::Done; }
  bool failed() const noexcept { return phase_ == Phase::Failed; }
  const FaultRecord& failure() const noexcept { return failure_; }
  double span_m() const noexcept { return z_max_ - z_min_; }
  double centre_raw_m() const noexcept { return 0.5 * (z_max_ + z_min_); }
  double tare_counts() const noexcept { return tare_counts_; }
  bool centre_found() const noexcept { return centre_found_; }

 private:
  Output fail(FaultCode code, double value, double limit) noexcept;
  void rotate_track(double z) noexcept;
  double turn_torque() noexcept;
  void estimate(const Sample& s) noexcept;

  CenteringConfig cfg_;
  CalibrationConfig cal_;
  double dt_s_;
  Phase phase_ = Phase::Idle;
  FaultRecord failure_{};
  std::int64_t ticks_ = 0;
  // Tare
  std::int64_t tare_n_ = 0;
  double tare_sum_ = 0.0;
  double tare_counts_ = 0.0;
  double rest_min_ = 0.0, rest_max_ = 0.0;
  // Rotate
  bool have_z_ = false;
  double z_prev_ = 0.0;
  double z_min_ = 0.0, z_max_ = 0.0;
  double run_max_ = 0.0, run_min_ = 0.0;  // since the last turning point
  int direction_ = 0;                     // +1 rising, -1 falling, 0 unknown
  int reversals_ = 0;
  double path_m_ = 0.0;
  bool centre_found_ = false;
  bool below_centre_ = false;  // Approach: z was below the centre on the previous sample
  // Crank-rate estimate and loop
  double zdot_f_ = 0.0, zddot_f_ = 0.0;
  double rate_est_radps_ = 0.0;
  double integral_Nm_ = 0.0;
  double filter_alpha_ = 0.0;
  // Servo
  std::int64_t settled_ticks_ = 0;

 public:
  double crank_rate_estimate_radps() const noexcept { return rate_est_radps_; }
};

}  // namespace heave::rig
