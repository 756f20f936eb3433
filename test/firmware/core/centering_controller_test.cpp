// CenteringController against an ideal scotch yoke driven at the commanded torque: it must find
// the span and the centre, end on the branch where positive torque raises z, and fault on a wrong
// stroke, a yoke that never stops, and a crank that never turns.
#include "heave/rig/centering_controller.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "heave/rig/control_law.hpp"

namespace heave::rig {
namespace {

struct Yoke {
  double R = 0.0635, phi = 0.0, omega = 0.0, J = 0.08, b = 0.5, gear = 22.0;
  double offset_m = 0.2;  // the encoder's zero is arbitrary
  bool stuck = false;
  double z() const { return offset_m + R * std::sin(phi); }
  void step(double torque_Nm) {
    for (int i = 0; i < 10; ++i) {
      omega += 1e-4 * (gear * torque_Nm - b * omega) / J;
      if (stuck) omega = 0;
      phi += 1e-4 * omega;
    }
  }
};

struct Outcome {
  CenteringController::Phase end;
  FaultCode fault;
  double centre_m, span_m, max_speed_mps;
  Yoke yoke;
};

Outcome run(RigConfig cfg, Yoke y, bool moving_load_cell = false) {
  CenteringController cc(cfg.centering, cfg.calibration, 1e-3);
  ControlLaw law(cfg.control);
  cc.start();
  double torque = 0, z_prev = y.z(), vmax = 0;
  for (int k = 0; k < 60000 && !cc.done() && !cc.failed(); ++k) {
    y.step(torque);
    if (moving_load_cell) y.phi += 1e-3 * std::sin(k * 0.01);  // pushed around: never at rest
    Sample s;
    s.fresh = {true, true, true, true};
    s.all_fresh = true;
    s.z_raw_m = std::round(y.z() * 1e6) * 1e-6;  // 1 µm quantisation
    s.zdot_mps = (s.z_raw_m - z_prev) / 1e-3;
    z_prev = s.z_raw_m;
    s.loadcell_raw = 1000 + (k % 3);
    vmax = std::max(vmax, std::abs(s.zdot_mps));
    const CenteringController::Output o = cc.update(s);
    if (!o.enable)
      torque = 0;
    else if (!o.servo)
      torque = law.open_loop(o.torque_Nm).torque_Nm;
    else
      torque = law.update(o.z_ref_m, 0, 0, s.z_raw_m - cc.centre_raw_m(), s.zdot_mps).torque_Nm;
  }
  return Outcome{cc.phase(), cc.failure().code, cc.centre_raw_m(), cc.span_m(), vmax, y};
}

class Centering : public ::testing::TestWithParam<double> {};

TEST_P(Centering, FindsSpanAndCentreFromAnyCrankAngle) {
  RigConfig cfg;
  Yoke y;
  y.phi = GetParam();
  const Outcome r = run(cfg, y);
  ASSERT_EQ(r.end, CenteringController::Phase::Done) << "fault " << int(r.fault);
  EXPECT_NEAR(r.span_m, 2 * y.R, 3e-6);
  EXPECT_NEAR(r.centre_m, y.offset_m, 3e-6);
  EXPECT_NEAR(r.yoke.z(), y.offset_m, cfg.centering.settle_tolerance_m);
  EXPECT_GT(std::cos(r.yoke.phi), 0.0) << "stable branch";
  // The crank-rate loop keeps the slow turn slow, dead points included.
  EXPECT_LT(r.max_speed_mps, 2.0 * cfg.centering.speed_mps);
}

INSTANTIATE_TEST_SUITE_P(StartAngles, Centering, ::testing::Values(0.0, 1.2, 1.5707, 2.5, 3.3, 4.71, 5.9));

TEST(CenteringController, TareIsTheMeanAtRest) {
  RigConfig cfg;
  CenteringController cc(cfg.centering, cfg.calibration, 1e-3);
  cc.start();
  Sample s;
  s.fresh = {true, true, true, true};
  for (int i = 0; i < cfg.calibration.tare_samples; ++i) {
    s.loadcell_raw = 500 + (i % 2) * 2;
    EXPECT_FALSE(cc.update(s).enable) << "the drive stays off while taring";
  }
  EXPECT_EQ(cc.phase(), CenteringController::Phase::Rotate);
  EXPECT_NEAR(cc.tare_counts(), 501.0, 1e-9);
}

TEST(CenteringController, WrongStrokeIsAFault) {
  RigConfig cfg;
  cfg.centering.stroke_m = 0.10;
  Yoke y;
  const Outcome r = run(cfg, y);
  EXPECT_EQ(r.end, CenteringController::Phase::Failed);
  EXPECT_EQ(r.fault, FaultCode::StrokeMismatch);
}

TEST(CenteringController, NeverAtRestAndNeverTurningAreFaults) {
  RigConfig cfg;
  cfg.centering.timeout_s = 5.0;
  const Outcome moving = run(cfg, Yoke{}, true);
  EXPECT_EQ(moving.fault, FaultCode::TareNotAtRest);
  Yoke stuck;
  stuck.stuck = true;
  const Outcome r = run(cfg, stuck);
  EXPECT_EQ(r.fault, FaultCode::CenteringTimeout);
}

}  // namespace
}  // namespace heave::rig
