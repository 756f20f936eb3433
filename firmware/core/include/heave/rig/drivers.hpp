// Drivers: the four CANopen devices seen as calibrated signals (docs/design.md §3.4, docs/can.md).
// Frames are decoded as they arrive (on_frame); once per tick take() turns the TPDOs received since
// the last SYNC into one Sample in SI units, reading each mapped object where rig.toml's mapping
// puts it. A device whose TPDOs did not all arrive is not fresh: its previous value is held and it
// counts as lost for that tick. All of it is noexcept and allocation-free.
#pragma once

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <optional>

#include "heave/canopen/pdo.hpp"
#include "heave/rig/config.hpp"

namespace heave::rig {

enum class Device : std::uint8_t { Linear = 0, Rotary = 1, LoadCell = 2, Drive = 3 };
inline constexpr int kNumDevices = 4;
// The device's node id in the config.
std::uint8_t device_node(const RigConfig& cfg, Device d) noexcept;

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
  bool drive_fault = false;    // statusword bit 3
  bool drive_enabled = false;  // statusword: Operation enabled
  std::uint16_t drive_statusword = 0;
  std::uint16_t drive_fault_code = 0;  // 603Fh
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
  std::uint32_t stale_pdos = 0;  // TPDOs that arrived with no SYNC outstanding
};

class Drivers {
 public:
  explicit Drivers(const RigConfig& cfg) noexcept;

  void on_frame(const can_frame& f, std::int64_t rx_time_us) noexcept;
  // The tick sent a SYNC: TPDOs received from now on answer it.
  void sync_sent() noexcept;
  bool all_answered() const noexcept;
  bool sync_outstanding() const noexcept { return sync_outstanding_; }
  // Consume the answers to the last SYNC into a Sample (held values where not fresh).
  Sample take() noexcept;

  // Linear encoder centre found by centering [counts]; z_m is relative to it.
  void set_centre_counts(double centre_counts) noexcept { centre_counts_ = centre_counts; }
  double centre_counts() const noexcept { return centre_counts_; }
  void set_tare_counts(double tare) noexcept { tare_counts_ = tare; }
  double tare_counts() const noexcept { return tare_counts_; }

  // Heartbeats (CiA 301 heartbeat consumer): the last time each device's heartbeat was heard; -1
  // when never. Its PDOs do not count: a node whose heartbeat producer stopped is lost.
  std::int64_t last_heard_us(Device d) const noexcept { return last_heard_us_[static_cast<int>(d)]; }
  std::uint8_t node(Device d) const noexcept { return fields_[static_cast<int>(d)].node; }
  // The NMT state of the device's last heartbeat (0x05 operational; 0xFF before the first).
  std::uint8_t nmt_state(Device d) const noexcept { return nmt_state_[static_cast<int>(d)]; }
  BusEvents& events() noexcept { return events_; }
  const BusEvents& events() const noexcept { return events_; }

 private:
  struct Fields {
    std::uint8_t node = 0;
    std::uint8_t tpdos = 0;  // which TPDOs (bit 0: TPDO1, bit 1: TPDO2) the device sends
    // (TPDO number 0/1, field); bytes == 0: not mapped.
    struct Where {
      std::uint8_t pdo = 0;
      heave::canopen::PdoField field{};
    };
    Where value, flags, torque, current, error;
  };
  struct Latest {
    std::array<can_frame, 2> frame{};
    std::uint8_t got = 0;  // bits of the TPDOs received since the SYNC
  };
  void note_heard(Device d, std::int64_t t) noexcept;
  int index_of_node(std::uint8_t node) const noexcept;
  bool keep_pdo(int device, int pdo, const can_frame& f) noexcept;
  static std::uint32_t read_u(const Latest& l, const Fields::Where& w) noexcept;
  static std::int32_t read_i(const Latest& l, const Fields::Where& w) noexcept;
  bool fresh(int device) const noexcept;

  std::array<Fields, kNumDevices> fields_{};
  std::array<int, kNumDevices> dlc_tpdo1_{}, dlc_tpdo2_{};
  double m_per_count_;
  double rad_per_count_;
  double N_per_count_;
  double radius_m_;
  double dt_s_;
  double current_A_per_permille_;
  double centre_counts_ = 0.0;
  double tare_counts_;
  bool sync_outstanding_ = false;
  std::array<Latest, kNumDevices> latest_{};
  std::array<std::int64_t, kNumDevices> last_heard_us_{-1, -1, -1, -1};
  std::array<std::uint8_t, kNumDevices> nmt_state_{0xFF, 0xFF, 0xFF, 0xFF};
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

// Where the drive's RPDO1 (rig.toml's mapping) carries its fields: located once, at start-up, so
// the tick only writes them.
struct DriveRpdoLayout {
  canid_t can_id = 0;
  std::uint8_t dlc = 0;
  std::optional<heave::canopen::PdoField> controlword, target_torque;
  std::int32_t rated_torque_mNm = 0;
  static DriveRpdoLayout of(const RigConfig& cfg) noexcept;
};

// The drive's RPDO1: controlword and the target torque [N m] at the motor shaft in per mille of the
// rated torque, saturating at the int16 range; a non-finite torque encodes 0.
can_frame encode_drive_rpdo(const DriveRpdoLayout& layout, std::uint16_t controlword, double torque_Nm) noexcept;
inline can_frame encode_drive_rpdo(const RigConfig& cfg, std::uint16_t controlword, double torque_Nm) noexcept {
  return encode_drive_rpdo(DriveRpdoLayout::of(cfg), controlword, torque_Nm);
}
// Target torque in per mille of rated_torque_mNm, saturated; non-finite -> 0.
std::int16_t torque_to_permille(double torque_Nm, std::int32_t rated_torque_mNm) noexcept;

}  // namespace heave::rig
