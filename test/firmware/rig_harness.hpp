// Test harness around RigCore + MockRig: ticks the pair in lockstep and checks every drive
// command (finite, within the limit, zero torque whenever the core says the drive is off).
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/common/messages.hpp"
#include "heave/common/waveform.hpp"
#include "heave/rig/faults.hpp"
#include "heave/rig/rig_core.hpp"

#include "rig_mock.hpp"

namespace heave::rig::test {

inline RigConfig test_config() {
  RigConfig c;
  c.centering.settle_time_s = 0.1;
  return c;
}

struct Harness {
  explicit Harness(const RigConfig& c = test_config()) : cfg(c), core(c) {}

  RigConfig cfg;
  RigCore core;
  MockRig rig;
  FrameOutbox out;
  std::int64_t t_us = 1'000'000;
  std::int64_t cmd_seq = 0;
  std::int64_t pol_seq = 0;
  std::int64_t run_id = 7;
  std::vector<heave::trial_t> trials;
  std::vector<heave::raw_sample_t> raws;
  long bad_commands = 0;
  bool collect_raw = true;

  void tick() {
    core.tick(t_us, out);
    check_command();
    rig.handle(core, out, t_us);
    t_us += 1000;
    heave::trial_t t;
    while (core.pop_trial(t)) trials.push_back(t);
    heave::raw_sample_t r;
    while (core.pop_raw(r))
      if (collect_raw) raws.push_back(r);
  }
  void ticks(int n) {
    for (int i = 0; i < n; ++i) tick();
  }
  bool run_until(const std::function<bool()>& done, int max_ticks) {
    for (int i = 0; i < max_ticks; ++i) {
      if (done()) return true;
      tick();
    }
    return done();
  }
  // The drive's RPDO1 (controlword, target torque in per mille of 6076h) then SYNC, once booted.
  void check_command() {
    bool has_sync = false;
    for (const can_frame& f : out) has_sync = has_sync || co::parse_sync(f).has_value();
    if (!has_sync) return;  // a boot cycle: NMT and SDO only
    ASSERT_GE(out.count, 2u);
    ASSERT_EQ(out.frames[0].can_id, co::rpdo_id(1, 4)) << "first frame of every tick is the drive's RPDO1";
    ASSERT_EQ(out.frames[0].can_dlc, 4);
    const auto permille = static_cast<std::int16_t>(out.frames[0].data[2] | (out.frames[0].data[3] << 8));
    const double tq = double(permille) * cfg.devices.rated_torque_mNm * 1e-6;
    const bool ok = std::isfinite(tq) && std::abs(tq) <= cfg.control.torque_limit_Nm + 1e-4 &&
                    (!core.drive_disabled() || permille == 0);
    if (!ok) ++bad_commands;
    const auto sync = co::parse_sync(out.frames[1]);
    ASSERT_TRUE(sync.has_value()) << "second frame is SYNC";
    ASSERT_GE(sync->counter, 1);
  }
  // Until every device is configured and started (docs/can.md, "Boot sequence").
  void boot() {
    ASSERT_TRUE(run_until([&] { return core.booted(); }, 2000)) << "the boot did not finish";
  }

  CommandDecision command(std::int8_t cmd) {
    return core.submit_command(heave::make_command(run_id, ++cmd_seq, cmd, t_us));
  }
  PolicyDecision policy(heave::Preset preset, double period_s, double amplitude_m, std::int64_t seq = -1) {
    return policy(heave::Waveform::preset_params(preset), period_s, amplitude_m, seq);
  }
  PolicyDecision policy(const heave::Waveform::Params& p, double period_s, double amplitude_m, std::int64_t seq = -1) {
    pol_seq = seq >= 0 ? seq : pol_seq + 1;
    return core.submit_policy(heave::make_policy(run_id, pol_seq, p, period_s, amplitude_m, t_us));
  }
  std::int8_t state() const { return core.state(); }
  FaultCode fault() const { return static_cast<FaultCode>(core.status_snapshot().fault_code); }
  // Ticks until the status (published at status_rate_hz) catches up.
  heave::status_t status() {
    ticks(int(1.0 / (cfg.link.status_rate_hz * cfg.control.tick_period_s)) + 1);
    return core.status_snapshot();
  }

  void centre() {
    boot();
    ticks(2);  // first contact: CENTER is refused until every device has answered a SYNC
    ASSERT_TRUE(command(heave::command_t::CENTER).accepted);
    ASSERT_TRUE(run_until([&] { return state() == heave::status_t::READY || state() == heave::status_t::FAULT; },
                          int(cfg.centering.timeout_s * 1000) + 10));
    ASSERT_EQ(state(), std::int8_t{heave::status_t::READY}) << status().fault_message;
  }
  void start_sine(double period_s = 1.0, double amplitude_m = 0.04) {
    centre();
    ASSERT_TRUE(policy(heave::Preset::Sine, period_s, amplitude_m).accepted);
    ASSERT_TRUE(command(heave::command_t::START).accepted);
  }
};

}  // namespace heave::rig::test
