// libFuzzer target: heave-rig's TOML config loader (parse_config) on arbitrary text.
// Invariants: it either throws ConfigError with a message that names the source, or returns a
// config that passes validate_config, has only finite numbers inside the documented ranges'
// basic signs, and a key_file without NUL. Any other exception escaping is a bug (the rig would
// die with a message that names nothing).
#include <string>
#include <string_view>

#include "heave/rig/config.hpp"

#include "fuzz_common.hpp"

namespace {

void check_finite(const heave::rig::RigConfig& c) {
  const double values[] = {c.calibration.linear_m_per_count,
                           c.calibration.loadcell_N_per_count,
                           c.calibration.loadcell_tare_counts,
                           c.calibration.tare_rest_tolerance_m,
                           c.calibration.effective_radius_m,
                           c.reward.mass_kg,
                           c.reward.min_work_J,
                           c.centering.stroke_m,
                           c.centering.stroke_tolerance_m,
                           c.centering.speed_mps,
                           c.centering.torque_Nm,
                           c.centering.speed_kp_Nms_per_rad,
                           c.centering.speed_ki_Nm_per_rad,
                           c.centering.reversal_hysteresis_m,
                           c.centering.timeout_s,
                           c.centering.settle_tolerance_m,
                           c.centering.settle_speed_mps,
                           c.centering.settle_time_s,
                           c.control.tick_period_s,
                           c.control.kp_Nm_per_m,
                           c.control.kd_Nms_per_m,
                           c.control.kd_filter_hz,
                           c.control.ff_Nm_per_mps,
                           c.control.ff_Nm_per_mps2,
                           c.control.torque_limit_Nm,
                           c.control.torque_rate_limit_Nm_per_s,
                           c.control.ramp_speed_mps,
                           c.safety.travel_limit_m,
                           c.safety.speed_limit_mps,
                           c.safety.saturation_max_s,
                           c.safety.heartbeat_timeout_s,
                           c.safety.host_watchdog_s,
                           c.safety.linear_jump_m,
                           c.safety.rotary_jump_rad,
                           c.safety.loadcell_limit_N,
                           c.link.status_rate_hz,
                           c.limits.max_amplitude_m,
                           c.limits.max_speed_mps,
                           c.limits.max_accel_mps2,
                           c.limits.min_period_s,
                           c.limits.max_period_s};
  for (double v : values) HEAVE_FUZZ_CHECK(std::isfinite(v));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  heave::rig::RigConfig cfg;
  try {
    cfg = heave::rig::parse_config(text, "fuzz.toml");
  } catch (const heave::rig::ConfigError& e) {
    const std::string what = e.what();
    HEAVE_FUZZ_CHECK(what.find("fuzz.toml") != std::string::npos);           // says which file
    HEAVE_FUZZ_CHECK(what.size() > std::string_view("fuzz.toml: ").size());  // and what is wrong
    return 0;
  }
  check_finite(cfg);
  heave::rig::validate_config(cfg);  // must not throw: parse_config already ran it
  HEAVE_FUZZ_CHECK(cfg.control.tick_period_s > 0.0 && cfg.control.torque_limit_Nm > 0.0);
  HEAVE_FUZZ_CHECK(cfg.limits.max_amplitude_m > 0.0 && cfg.limits.min_period_s > 0.0);
  HEAVE_FUZZ_CHECK(cfg.safety.lost_samples_limit >= 1 && cfg.calibration.rotary_counts_per_rev >= 4);
  HEAVE_FUZZ_CHECK(cfg.link.key_file.find('\0') == std::string::npos);
  return 0;
}
