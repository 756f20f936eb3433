// RigConfig: every calibration, gain, limit and timeout of heave-rig, loaded from TOML
// (firmware/config/rig.toml documents each key and its unit). load_config() range-checks every value
// and throws ConfigError naming the key, the value and the allowed range, before anything moves.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "heave/common/error.hpp"
#include "heave/common/rig_spec.hpp"
#include "heave/common/waveform.hpp"
#include "heave/rig/devices_config.hpp"

namespace heave::rig {

struct CalibrationConfig {
  // The defaults are the rig of heave/common/rig_spec.hpp (the one heave-sim emulates).
  double linear_m_per_count = rig_spec::kLinearEncoderCountM;          // linear encoder scale [m/count]
  std::int32_t rotary_counts_per_rev = rig_spec::kRotaryCountsPerRev;  // rotary encoder x4 quadrature [counts/rev]
  double loadcell_N_per_count = 1.0 / rig_spec::kLoadCellCountsPerN;   // load-cell gain [N/count]
  double loadcell_tare_counts = rig_spec::kLoadCellOffsetCounts;       // initial tare until one is measured [counts]
  std::int32_t tare_samples = 200;                                     // samples averaged for a tare at rest [-]
  double tare_rest_tolerance_m = 2.0e-4;                               // z may move at most this during a tare [m]
  double effective_radius_m = rig_spec::kReferenceRadius_m;            // x = angle * radius for the reward [m]
  bool operator==(const CalibrationConfig&) const = default;
};

struct RewardConfig {
  double mass_kg = rig_spec::kRewardMass_kg;  // m of eq. 3.3 [kg] (the rigid wing's mass)
  double min_work_J = 1e-6;                   // below this a period carries NO_ENERGY [J]
  bool operator==(const RewardConfig&) const = default;
};

struct CenteringConfig {
  double stroke_m = rig_spec::kStroke_m;  // configured stroke 2R of the scotch yoke [m]
  double stroke_tolerance_m = 0.005;      // |span - stroke| above this is a fault [m]
  double speed_mps = 0.05;                // slow turn: crank rate target = speed_mps / (stroke_m / 2) [m/s]
  double torque_Nm = 0.3;                 // largest |torque| the slow turn may use [N m]
  double speed_kp_Nms_per_rad = 0.01;     // speed loop: motor torque per crank rate error [N m s/rad]
  double speed_ki_Nm_per_rad = 0.01;      // speed loop: integral gain [N m/rad]
  double reversal_hysteresis_m = 0.002;   // z must fall back this far to count a turning point [m]
  double timeout_s = 40.0;                // whole centering must finish within this [s]
  double settle_tolerance_m = 0.001;      // |z| below this counts as centred [m]
  double settle_speed_mps = 0.01;         // |z-dot| below this counts as at rest [m/s]
  double settle_time_s = 0.2;             // centred and at rest for this long -> READY [s]
  bool operator==(const CenteringConfig&) const = default;
};

struct ControlConfig {
  double tick_period_s = rig_spec::kTick_s;    // control period (1 kHz) [s]
  double kp_Nm_per_m = 300.0;                  // proportional gain on z error [N m/m]
  double kd_Nms_per_m = 5.0;                   // derivative gain on filtered velocity error [N m s/m]
  double kd_filter_hz = 100.0;                 // low-pass cutoff of the velocity for Kd [Hz]
  double ff_Nm_per_mps = 0.0;                  // feed-forward on reference velocity [N m s/m]
  double ff_Nm_per_mps2 = 0.05;                // feed-forward on reference acceleration [N m s^2/m]
  double torque_limit_Nm = 1.4;                // saturation of the command [N m] (motor shaft)
  double torque_rate_limit_Nm_per_s = 2000.0;  // slew limit of the command [N m/s]
  double ramp_speed_mps = 0.02;                // speed of the reference ramp to centre on stop [m/s]
  bool operator==(const ControlConfig&) const = default;
};

struct SafetyConfig {
  double travel_limit_m = 0.06;          // |z| beyond this (centred) is a fault [m]
  double speed_limit_mps = 1.5;          // |z-dot| beyond this is a fault [m/s]
  double saturation_max_s = 0.5;         // torque saturated longer than this is a fault [s]
  std::int32_t lost_samples_limit = 20;  // SYNCs in a row without every PDO -> fault [-]
  double heartbeat_timeout_s = 0.5;      // a device silent this long -> fault [s]
  double host_watchdog_s = 5.0;          // RUNNING without policy/command this long -> stop [s]
  double linear_jump_m = 0.005;          // z change between two samples above this -> fault [m]
  double rotary_jump_rad = 0.5;          // angle change between two samples above this -> fault [rad]
  double loadcell_limit_N = 200.0;       // |F_z| above this -> fault [N]
  bool operator==(const SafetyConfig&) const = default;
};

struct LinkConfig {
  double status_rate_hz = 20.0;  // HEAVE_STATUS publishing rate [Hz]
  bool raw_samples = true;       // queue one raw_sample_t per tick for HEAVE_RAW [-]
  // HMAC-SHA256 key (hex, mode 600): when set only signed, fresh policies/commands pass
  // (docs/hardening.md). Relative to the config file's directory. "" = no key: heave-rig then
  // refuses to start unless allow_unsigned says unsigned operation is meant (secure by default).
  std::string key_file;
  bool allow_unsigned = false;  // run without a key, accepting unsigned messages from anyone [-]
  bool operator==(const LinkConfig&) const = default;
};

struct RigConfig {
  CalibrationConfig calibration;
  RewardConfig reward;
  CenteringConfig centering;
  ControlConfig control;
  SafetyConfig safety;
  LinkConfig link;
  DevicesConfig devices;
  // The rig's own limits, the last word on every policy; amplitude below the stroke's half.
  heave::WaveformLimits limits{0.055, 1.0, 40.0, 0.25, 10.0};
  bool operator==(const RigConfig&) const = default;
};

using ConfigError = heave::ConfigError;

// Parse and range-check a TOML file / text. Unknown keys are errors too (a typo must not silently
// leave a default in force). `source` names the file in messages.
RigConfig load_config(const std::string& path);
RigConfig parse_config(std::string_view toml_text, std::string_view source = "<string>");
// Cross-field checks (also run by load/parse); throws ConfigError.
void validate_config(const RigConfig& cfg);

}  // namespace heave::rig
