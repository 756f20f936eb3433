// Drivers: the four CAN devices seen as calibrated signals (docs/design.md §3.4, §4). Frames are decoded as
// they arrive (on_frame); once per tick take() turns the PDOs that echo the last SYNC into one
// Sample in SI units. A PDO with a stale counter is not fresh: the previous value is held and the
// device counts as lost for that tick. All of it is noexcept and allocation-free.
#pragma once

#include <linux/can.h>

#include <array>
#include <cstdint>

#include "heave/common/can_frames.hpp"
#include "heave/rig/config.hpp"

namespace heave::rig {

enum class Device : std::uint8_t { Linear = 0, Rotary = 1, LoadCell = 2, Drive = 3 };
inline constexpr int kNumDevices = 4;
heave::can::Node device_node(Device d) noexcept;

// One tick's calibrated sensor values.
struct Sample {
  double z_raw_m = 0.0;     // linear encoder counts * scale, not centred [m]
  double z_m = 0.0;         // centred height (z_raw - centre) [m]
  double zdot_mps = 0.0;    // finite difference of z over the ticks since the last fresh sample [m/s]
  double angle_rad = 0.0;   // unwrapped wing angle [rad]
  double rate_radps = 0.0;  // finite difference of the angle [rad/s]
  double xdot_mps = 0.0;    // rate * effective radius [m/s]
  double force_N = 0.0;     // (raw - tare) * gain [N]
  std::int32_t loadcell_raw = 0;
  double drive_current_A = 0.0;
  double dz_m = 0.0;                      // z change since the previous fresh linear sample [m]
  double dangle_rad = 0.0;                // angle change since the previous fresh rotary sample [rad]
  std::array<bool, kNumDevices> fresh{};  // answered the last SYNC
  bool all_fresh = false;
  bool answer_expected = false;  // a SYNC was outstanding (false on the first tick: nothing is lost)
  bool linear_signal_error = false;
  bool rotary_signal_error = false;
  bool loadcell_over_range = false;
  bool drive_fault = false;
  bool drive_enabled = false;
  std::uint16_t drive_fault_code = 0;
};

// Events that are not per-tick samples: latched until the safety check reads and clears them.
struct BusEvents {
  bool bus_off = false;
  bool error_passive = false;
  bool rx_overflow = false;
  bool emergency = false;
  std::uint8_t emergency_node = 0;
  std::uint16_t emergency_code = 0;
  bool not_operational = false;
  std::uint8_t not_operational_node = 0;
  std::uint8_t not_operational_state = 0;
  std::uint32_t unknown_frames = 0;
  std::uint32_t stale_pdos = 0;  // PDOs whose counter did not match the SYNC they answered
};

class Drivers {
 public:
  explicit Drivers(const RigConfig& cfg) noexcept;

  void on_frame(const can_frame& f, std::int64_t rx_time_us) noexcept;
  // The tick sent SYNC `counter`: PDOs echoing it are fresh from now on.
  void sync_sent(std::uint8_t counter) noexcept;
  bool all_answered() const noexcept;
  // Consume the answers to the last SYNC into a Sample (held values where not fresh).
  Sample take() noexcept;

  // Linear encoder centre found by centering [counts]; z_m is relative to it.
  void set_centre_counts(double centre_counts) noexcept { centre_counts_ = centre_counts; }
  double centre_counts() const noexcept { return centre_counts_; }
  void set_tare_counts(double tare) noexcept { tare_counts_ = tare; }
  double tare_counts() const noexcept { return tare_counts_; }

  // Heartbeats: last time each device was heard (any frame counts as alive, like CANopen's
  // heartbeat consumer fed by the node's heartbeat). -1 when never heard.
  std::int64_t last_heard_us(Device d) const noexcept { return last_heard_us_[static_cast<int>(d)]; }
  BusEvents& events() noexcept { return events_; }
  const BusEvents& events() const noexcept { return events_; }

 private:
  struct Latest {
    std::int32_t value = 0;
    std::uint8_t counter = 0;
    std::uint8_t flags = 0;
    std::uint16_t extra = 0;
    bool valid = false;  // a PDO arrived since the last take()
  };
  void note_heard(Device d, std::int64_t t) noexcept;

  double m_per_count_;
  double rad_per_count_;
  double N_per_count_;
  double radius_m_;
  double dt_s_;
  double centre_counts_ = 0.0;
  double tare_counts_;
  std::uint8_t expected_ = 0;
  bool sync_outstanding_ = false;
  std::array<Latest, kNumDevices> latest_{};
  std::array<std::int64_t, kNumDevices> last_heard_us_{-1, -1, -1, -1};
  // Held state between fresh samples.
  Sample held_{};
  bool have_linear_ = false;
  bool have_rotary_ = false;
  std::int32_t last_linear_counts_ = 0;
  std::int32_t last_rotary_counts_ = 0;
  std::int64_t rotary_unwrapped_ = 0;
  int ticks_since_linear_ = 0;
  int ticks_since_rotary_ = 0;
  BusEvents events_{};
};

// DRIVE_COMMAND for a torque [N m] at the motor shaft; non-finite torque encodes 0 and disabled.
can_frame encode_drive_command(double torque_Nm, bool enable, std::uint8_t counter) noexcept;

}  // namespace heave::rig
