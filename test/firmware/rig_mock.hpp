// A small scripted rig for RigCore's tests (libfranka style): a scotch-yoke crank turned by the
// motor torque, the wing spinning with the heave, and the four CAN devices answering each SYNC
// with PDOs echoing its counter. Allocation-free, so the allocation test can run it too.
// Fault knobs let each test break one thing at a time.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "heave/common/can_frames.hpp"
#include "heave/rig/rig_core.hpp"

namespace heave::rig::test {

namespace can = heave::can;

struct MockRig {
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

  // Drive
  double torque_Nm = 0.0;
  bool enabled = false;
  std::uint8_t last_command_counter = 0;
  long commands = 0;

  // Fault knobs
  int silent[4] = {0, 0, 0, 0};  // answer no PDO for this many SYNCs, per device
  bool stale_linear = false;     // linear encoder echoes the wrong counter
  bool linear_signal_error = false;
  bool loadcell_over_range = false;
  bool drive_fault = false;
  std::int32_t linear_jump_counts = 0;  // added once to the next linear PDO
  bool heartbeats = true;
  double t_s = 0.0;
  double next_heartbeat_s = 0.0;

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

  // Hand every frame of the outbox to the devices; their answers go straight into the core.
  void handle(RigCore& core, const FrameOutbox& out, std::int64_t now_us) noexcept {
    for (const can_frame& f : out) {
      can::DriveCommand c;
      can::Sync s;
      if (can::decode(f, c)) {
        torque_Nm = can::lsb_to_torque(c.torque_lsb);
        enabled = c.enable == 1 && !drive_fault;
        last_command_counter = c.counter;
        ++commands;
      } else if (can::decode(f, s)) {
        step(1e-3);
        answer(core, s.counter, now_us);
      }
    }
  }

  void answer(RigCore& core, std::uint8_t k, std::int64_t now_us) noexcept {
    if (heartbeats && t_s >= next_heartbeat_s) {
      next_heartbeat_s += 0.1;
      for (auto n : {can::Node::LinearEncoder, can::Node::RotaryEncoder, can::Node::LoadCell, can::Node::Drive})
        core.on_frame(can::encode(can::Heartbeat{n, can::Heartbeat::kOperational}), now_us);
    }
    if (silent[0] > 0)
      --silent[0];
    else {
      can::LinearEncoderPdo p;
      // A 32-bit counter wraps; so does the mock (the fuzzer injects jumps of any size).
      p.counts = static_cast<std::int32_t>(static_cast<std::uint32_t>(zero_counts) +
                                           static_cast<std::uint32_t>(std::lround(z() * 1e6)) +
                                           static_cast<std::uint32_t>(linear_jump_counts));
      linear_jump_counts = 0;
      p.counter = stale_linear ? std::uint8_t(k - 1) : k;
      p.status = linear_signal_error ? can::LinearEncoderPdo::kSignalError : 0;
      core.on_frame(can::encode(p), now_us);
    }
    if (silent[1] > 0)
      --silent[1];
    else {
      can::RotaryEncoderPdo p;
      p.counts = static_cast<std::int32_t>(std::lround(psi / (2.0 * std::numbers::pi) * 5000.0));
      p.counter = k;
      core.on_frame(can::encode(p), now_us);
    }
    if (silent[2] > 0)
      --silent[2];
    else {
      can::LoadCellPdo p;
      p.raw = static_cast<std::int32_t>(static_cast<std::uint32_t>(loadcell_offset) +
                                        static_cast<std::uint32_t>(std::lround(force_N * loadcell_counts_per_N)));
      p.counter = k;
      p.flags = loadcell_over_range ? can::LoadCellPdo::kOverRange : 0;
      core.on_frame(can::encode(p), now_us);
    }
    if (silent[3] > 0)
      --silent[3];
    else {
      can::DrivePdo p;
      p.counter = k;
      p.status = std::uint8_t((enabled ? can::DrivePdo::kEnabled : 0) | (drive_fault ? can::DrivePdo::kFault : 0));
      p.fault_code = drive_fault ? 0x2310 : 0;
      core.on_frame(can::encode(p), now_us);
    }
  }
};

}  // namespace heave::rig::test
