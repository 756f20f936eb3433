// A small scripted rig for RigCore's tests (libfranka style): a scotch-yoke crank turned by the
// motor torque, the wing spinning with the heave, and the four CANopen devices of docs/can.md's
// default configuration (canopen::Slave each: NMT, SDO, heartbeats, PDOs by the mapping the rig
// writes; the drive a CiA 402 state machine). Allocation-free, so the allocation test can run it too.
// Fault knobs let each test break one thing at a time.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <tuple>

#include "heave/canopen/cia402.hpp"
#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/canopen/slave.hpp"
#include "heave/rig/rig_core.hpp"

namespace heave::rig::test {

namespace co = heave::canopen;

struct MockRig {
  MockRig(const MockRig&) = delete;
  MockRig& operator=(const MockRig&) = delete;
  MockRig() {
    using co::Access;
    using co::od_entry;
    for (co::Slave* s : {&linear, &rotary}) {
      Encoder& e = s == &linear ? lin : rot;
      s->add(od_entry(0x6004, 0, Access::ReadOnly, e.position));
      s->add(od_entry(0x6501, 0, Access::ReadOnly, e.resolution));
      s->add(od_entry(0x6503, 0, Access::ReadOnly, e.alarms));
    }
    lin.resolution = 1000;
    rot.resolution = 5000;
    loadcell.add(od_entry(0x9130, 1, Access::ReadOnly, ai_value));
    loadcell.add(od_entry(0x6150, 1, Access::ReadOnly, ai_status));
    for (auto [index, access, bytes, ptr] : {std::tuple{0x603F, Access::ReadOnly, 2, (void*)&error_code},
                                             {0x6040, Access::ReadWrite, 2, (void*)&controlword},
                                             {0x6041, Access::ReadOnly, 2, (void*)&statusword},
                                             {0x6060, Access::ReadWrite, 1, (void*)&mode},
                                             {0x6061, Access::ReadOnly, 1, (void*)&mode},
                                             {0x6064, Access::ReadOnly, 4, (void*)&position_actual},
                                             {0x606C, Access::ReadOnly, 4, (void*)&velocity_actual},
                                             {0x6071, Access::ReadWrite, 2, (void*)&target_permille},
                                             {0x6075, Access::ReadWrite, 4, (void*)&rated_current_mA},
                                             {0x6076, Access::ReadWrite, 4, (void*)&rated_torque_mNm},
                                             {0x6077, Access::ReadOnly, 2, (void*)&torque_actual},
                                             {0x6078, Access::ReadOnly, 2, (void*)&current_actual}})
      drive.add(co::OdEntry{static_cast<std::uint16_t>(index),
                            0,
                            access,
                            {static_cast<std::uint8_t*>(ptr), static_cast<std::size_t>(bytes)},
                            static_cast<std::size_t>(bytes),
                            false});
    power.boot();
  }
  // Plant (output side of the 22:1 gearbox).
  double R_m = 0.0635;
  double gear = 22.0;
  double J_kgm2 = 0.08;    // motor rotor reflected + carriage
  double b_Nmsprad = 0.5;  // viscous losses of gearbox, yoke and water
  double phi = 0.4;        // crank angle [rad]
  double omega = 0.0;      // crank rate [rad/s]
  double psi = 0.0;        // wing angle [rad]
  double psi_rate = 0.0;   // [rad/s]
  double zdot_prev = 0.0;
  double force_N = 0.0;
  std::int32_t zero_counts = 73412;
  std::int32_t loadcell_offset = 151237;
  double loadcell_counts_per_N = 20000.0;

  // Devices (docs/can.md's default configuration)
  struct Encoder {
    std::uint32_t position = 0, resolution = 0;
    std::uint16_t alarms = 0;
  } lin, rot;
  std::int32_t ai_value = 0;
  std::uint8_t ai_status = 0;
  std::uint16_t error_code = 0, controlword = 0, statusword = 0;
  std::int8_t mode = 0;
  std::int32_t position_actual = 0, velocity_actual = 0;
  std::int16_t target_permille = 0, torque_actual = 0, current_actual = 0;
  std::uint32_t rated_current_mA = 1000, rated_torque_mNm = 100;
  co::Slave linear{1, {0x00030196, 0x48454156, 1, 0, 1}}, rotary{2, {0x00020196, 0x48454156, 2, 0, 2}},
      loadcell{3, {0x00000194, 0x48454156, 3, 0, 3}}, drive{4, {0x00020192, 0x48454156, 4, 0, 4}};
  co::cia402::DeviceStateMachine power;
  bool powered = false;

  // Drive as the plant sees it
  double torque_Nm = 0.0;  // the target torque applied at the last SYNC
  bool enabled = false;    // Operation enabled at the last SYNC
  long commands = 0;       // RPDOs received

  // Fault knobs
  int silent[4] = {0, 0, 0, 0};  // send no TPDO for this many SYNCs, per device
  bool linear_signal_error = false;
  bool loadcell_over_range = false;
  bool drive_fault = false;
  std::int32_t linear_jump_counts = 0;  // added once to the next linear PDO
  bool heartbeats = true;
  double t_s = 0.0;

  double z() const noexcept { return R_m * std::sin(phi); }
  double zdot() const noexcept { return R_m * std::cos(phi) * omega; }

  void step(double dt) noexcept {
    const int n = 10;
    const double h = dt / n;
    const double tau = enabled ? torque_Nm * gear : 0.0;
    for (int i = 0; i < n; ++i) {
      omega += h * (tau - b_Nmsprad * omega) / J_kgm2;
      phi += h * omega;
    }
    const double zd = zdot();
    const double zdd = (zd - zdot_prev) / dt;
    zdot_prev = zd;
    force_N = 0.5 * zdd + 8.0 * zd * std::abs(zd);           // wing inertia + quadratic drag
    psi_rate += dt * (6.0 * std::abs(zd) - psi_rate) / 0.5;  // spins up with the heave
    psi += dt * psi_rate;
    t_s += dt;
  }

  co::Slave* slaves[4] = {&linear, &rotary, &loadcell, &drive};

  // Where the devices' frames go: straight into a core, or onto a bus (EchoDevices in the loop test).
  using Sink = void (*)(void* context, const can_frame& f, std::int64_t now_us) noexcept;
  Sink sink = nullptr;
  void* sink_context = nullptr;

  void deliver(const co::SlaveOutbox& out, std::int64_t now_us) noexcept {
    for (std::size_t i = 0; i < out.count; ++i) {
      if (!heartbeats && co::classify(out.frames[i].can_id).function == co::Function::Heartbeat) continue;
      sink(sink_context, out.frames[i], now_us);
    }
  }

  // Hand every frame of the outbox to the devices; their answers go straight into the core.
  void handle(RigCore& core, const FrameOutbox& out, std::int64_t now_us) noexcept {
    sink = [](void* c, const can_frame& f, std::int64_t t) noexcept { static_cast<RigCore*>(c)->on_frame(f, t); };
    sink_context = &core;
    handle_frames(out.begin(), out.end(), now_us);
  }

  void handle_frames(const can_frame* begin, const can_frame* end, std::int64_t now_us) noexcept {
    if (!powered) {
      powered = true;
      for (co::Slave* s : slaves) {
        co::SlaveOutbox o;
        s->power_on(now_us, o);
        deliver(o, now_us);
      }
    }
    for (const can_frame* f = begin; f != end; ++f) {
      if (co::parse_sync(*f)) {
        on_sync(now_us);
        continue;
      }
      const std::uint32_t before = drive.rpdo_count();
      for (co::Slave* s : slaves) {
        co::SlaveOutbox o;
        s->on_frame(*f, now_us, o);
        deliver(o, now_us);
      }
      commands += drive.rpdo_count() - before;
    }
  }

  void on_sync(std::int64_t now_us) noexcept {
    if (drive_fault && power.state() != co::cia402::State::Fault &&
        power.state() != co::cia402::State::FaultReactionActive) {
      power.fault(0x2310);
      power.fault_reaction_done();
    }
    if (!drive_fault) power.clear_fault_cause();
    if (drive.state() == co::NmtState::Operational) power.apply(controlword);
    enabled = power.state() == co::cia402::State::OperationEnabled;
    torque_Nm = enabled ? double(target_permille) * double(rated_torque_mNm) * 1e-6 : 0.0;
    step(1e-3);
    // A 32-bit position wraps; so does the mock (the fuzzer injects jumps of any size).
    lin.position = static_cast<std::uint32_t>(zero_counts) + static_cast<std::uint32_t>(std::lround(z() * 1e6)) +
                   static_cast<std::uint32_t>(linear_jump_counts);
    linear_jump_counts = 0;
    lin.alarms = linear_signal_error ? 1 : 0;
    rot.position = static_cast<std::uint32_t>(std::lround(psi / (2.0 * std::numbers::pi) * 5000.0));
    ai_value = static_cast<std::int32_t>(static_cast<std::uint32_t>(loadcell_offset) +
                                         static_cast<std::uint32_t>(std::lround(force_N * loadcell_counts_per_N)));
    ai_status = loadcell_over_range ? std::uint8_t{0x02} /* 6150h positive overload */ : 0;
    statusword = power.statusword();
    error_code = power.state() == co::cia402::State::Fault ? power.error_code() : 0;
    for (int i = 0; i < 4; ++i) {
      co::SlaveOutbox o;
      if (silent[i] > 0)
        --silent[i];
      else
        slaves[i]->on_sync(o);
      slaves[i]->poll(now_us, o);
      deliver(o, now_us);
    }
  }
};

}  // namespace heave::rig::test
