// libFuzzer target: the rig's decisions from CAN frames. A RigCore ticks against the honest
// MockRig of the firmware tests while the input injects arbitrary frames, corrupted PDOs, EMCYs,
// error frames, silent devices, commands and policies between ticks.
// Invariants after every tick: a control tick's first frame is the drive's RPDO1 with a finite
// target torque within control.torque_limit_Nm, zero whenever the core says the drive is off (boot
// cycles send none); FAULT and ESTOP have the drive off and never send enable operation; an accepted ESTOP is in force
// by the next tick; every status value is finite and the fault code is a known one.
#include <linux/can/error.h>

#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/common/can_frames.hpp"
#include "heave/rig/faults.hpp"
#include "heave/rig/rig_core.hpp"

#include "fuzz_common.hpp"
#include "rig_mock.hpp"

namespace {

using namespace heave;
using heave::rig::RigCore;
using S = heave::status_t;
using C = heave::command_t;

constexpr int kMaxTicks = 3000;

struct World {
  rig::RigConfig cfg;
  RigCore core;
  rig::test::MockRig devices;
  rig::FrameOutbox out;
  std::int64_t t_us = 1'000'000;
  std::int64_t cmd_seq = 0, pol_seq = 0;
  int ticks = 0;
  bool estop_sent = false;

  World() : cfg(config()), core(cfg) {}
  static rig::RigConfig config() {
    rig::RigConfig c;
    c.centering.settle_time_s = 0.05;
    return c;
  }

  void tick() {
    core.tick(t_us, out);
    check_outbox();
    estop_sent = false;  // checked on the tick right after it was accepted
    devices.handle(core, out, t_us);
    t_us += 1000;
    ++ticks;
    heave::trial_t tr;
    while (core.pop_trial(tr)) HEAVE_FUZZ_CHECK(std::isfinite(tr.reward));
    heave::raw_sample_t raw;
    while (core.pop_raw(raw)) {
    }
    check_status();
  }

  // Every control tick: the drive's RPDO1 (controlword, target torque) then SYNC; boot cycles send
  // NMT and SDO only. Torque is finite and within the limit, zero whenever the drive is off.
  void check_outbox() const {
    bool sync = false;
    for (const can_frame& f : out) sync = sync || canopen::parse_sync(f).has_value();
    const std::int8_t st = core.state();
    if (!sync) {
      for (const can_frame& f : out) HEAVE_FUZZ_CHECK(f.can_id != canopen::rpdo_id(1, 4));
      return;
    }
    HEAVE_FUZZ_CHECK(out.count >= 2 && out.frames[0].can_id == canopen::rpdo_id(1, 4) && out.frames[0].can_dlc == 4);
    const auto cw = static_cast<std::uint16_t>(out.frames[0].data[0] | out.frames[0].data[1] << 8);
    const auto permille = static_cast<std::int16_t>(out.frames[0].data[2] | out.frames[0].data[3] << 8);
    const double tq = permille * cfg.devices.rated_torque_mNm * 1e-6;
    HEAVE_FUZZ_CHECK(std::isfinite(tq) &&
                     std::abs(tq) <= cfg.control.torque_limit_Nm + cfg.devices.rated_torque_mNm * 1e-6);
    if (core.drive_disabled()) HEAVE_FUZZ_CHECK(permille == 0);
    const bool enabling = (cw & 0x000F) == 0x000F;  // enable operation
    if (st == S::FAULT || st == S::ESTOP) HEAVE_FUZZ_CHECK(permille == 0 && !enabling && core.drive_disabled());
    if (estop_sent) HEAVE_FUZZ_CHECK(st == S::ESTOP && permille == 0 && !enabling);
  }

  void check_status() const {
    const S s = core.status_snapshot();
    HEAVE_FUZZ_CHECK(s.state >= S::IDLE && s.state <= S::ESTOP);
    HEAVE_FUZZ_CHECK(s.fault_code >= 0 && s.fault_code < rig::kNumFaultCodes);
    for (double v : {s.z_m, s.z_ref_m, s.angle_rad, s.rate_radps, s.force_N, s.torque_Nm})
      HEAVE_FUZZ_CHECK(std::isfinite(v));
    if (s.fault_code != 0) HEAVE_FUZZ_CHECK(!s.fault_message.empty());
  }

  void command(std::int8_t code, fuzz::Bytes& in) {
    C m{};
    m.utime = t_us;
    m.run_id = 7;
    m.seq = (in.u8() & 1) ? ++cmd_seq : cmd_seq - in.u8() % 3;  // sometimes stale
    m.command = code;
    const rig::CommandDecision d = core.submit_command(m);
    HEAVE_FUZZ_CHECK(d.accepted == d.reason.empty());
    if (code == C::ESTOP) HEAVE_FUZZ_CHECK(d.accepted);  // e-stop gets through whatever its seq
    if (d.accepted && code == C::ESTOP) estop_sent = true;
  }

  void policy(fuzz::Bytes& in) {
    heave::policy_t m{};
    m.utime = t_us;
    m.run_id = 7;
    m.seq = (in.u8() & 1) ? ++pol_seq : pol_seq;
    const bool raw = in.u8() & 1;  // raw doubles (NaN, Inf, anything) or plausible ones
    m.period_s = raw ? in.f64() : in.in(0.1, 3.0);
    m.amplitude_m = raw ? in.f64() : in.in(0.0, 0.08);
    m.num_params = 5;
    for (int i = 0; i < 5; ++i) m.params.push_back(raw ? in.f64() : in.in(-1.5, 1.5));
    const rig::PolicyDecision d = core.submit_policy(m);
    HEAVE_FUZZ_CHECK(d.accepted || !d.reasons.empty());
    if (d.accepted) {
      HEAVE_FUZZ_CHECK(std::isfinite(m.period_s) && std::isfinite(m.amplitude_m));
      for (double p : m.params) HEAVE_FUZZ_CHECK(std::isfinite(p));
      HEAVE_FUZZ_CHECK(m.amplitude_m > 0.0 && m.amplitude_m <= cfg.limits.max_amplitude_m);
    }
  }

  // A TPDO of any of the five with arbitrary contents and a length that is right or any.
  void inject_pdo(fuzz::Bytes& in) {
    static constexpr canid_t kIds[] = {0x181, 0x182, 0x183, 0x184, 0x284};
    static constexpr std::uint8_t kDlc[] = {6, 6, 5, 8, 8};
    const std::uint8_t which = in.u8() % 5;
    can_frame f{};
    f.can_id = kIds[which];
    f.can_dlc = (in.u8() & 1) ? kDlc[which] : static_cast<std::uint8_t>(in.u8() % 9);
    for (std::uint8_t i = 0; i < f.can_dlc; ++i) f.data[i] = in.u8();
    core.on_frame(f, t_us);
  }

  void knob(fuzz::Bytes& in) {
    const std::uint8_t v = in.u8();
    switch (in.u8() % 6) {
      case 0:
        devices.silent[v % 4] = in.u8() % 64;
        break;
      case 1:
        devices.linear_jump_counts = static_cast<std::int32_t>(in.u32());
        break;
      case 2:
        devices.drive_fault = v & 1;
        break;
      case 3:
        devices.heartbeats = v & 1;
        break;
      case 4:
        devices.loadcell_over_range = v & 1;
        break;
      default:
        devices.linear_signal_error = v & 1;
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  World w;
  w.tick();
  w.tick();  // first contact
  while (in.left() > 0 && w.ticks < kMaxTicks) {
    switch (in.u8() % 10) {
      case 0: {  // any frame at all
        can_frame f;
        std::memset(&f, 0, sizeof f);
        f.can_id = in.u32();
        f.can_dlc = in.u8();
        for (auto& b : f.data) b = in.u8();
        w.core.on_frame(f, w.t_us);
        break;
      }
      case 1:
        w.inject_pdo(in);
        break;
      case 2: {
        can::Emergency e;
        const can::Node nodes[] = {can::Node::LinearEncoder, can::Node::RotaryEncoder, can::Node::LoadCell,
                                   can::Node::Drive, can::Node::Rig};
        e.node = nodes[in.u8() % 5];
        e.error_code = in.u16();
        e.error_register = in.u8();
        w.core.on_frame(can::encode(e), w.t_us);
        break;
      }
      case 3: {  // a SocketCAN error frame with any class bits
        can_frame f;
        std::memset(&f, 0, sizeof f);
        f.can_id = CAN_ERR_FLAG | (in.u32() & CAN_ERR_MASK);
        f.can_dlc = CAN_ERR_DLC;
        for (auto& b : f.data) b = in.u8();
        w.core.on_frame(f, w.t_us);
        break;
      }
      case 4: {
        const can::Node nodes[] = {can::Node::LinearEncoder, can::Node::RotaryEncoder, can::Node::LoadCell,
                                   can::Node::Drive};
        w.core.on_frame(can::encode(can::Heartbeat{nodes[in.u8() % 4], in.u8()}), w.t_us);
        break;
      }
      case 5:
        w.knob(in);
        break;
      case 6:
        w.command(static_cast<std::int8_t>(1 + in.u8() % 7), in);
        break;  // 7: unknown code
      case 7:
        w.policy(in);
        break;
      case 8:
        w.core.request_shutdown();
        break;
      default: {
        const int n = 1 + in.u8() % 64;
        for (int i = 0; i < n; ++i) w.tick();
      }
    }
    w.tick();
  }
  return 0;
}
