#include "heave/rig/config.hpp"

#include <cmath>
#include <set>

#include "heave/config/toml_section.hpp"

namespace heave::rig {

using config::parse_toml;
using config::read_config_file;
using config::TomlSection;

namespace {

std::string num(double v) { return config::format_number(v); }

void read_all(const toml::table& root, std::string_view src, RigConfig& c) {
  const std::set<std::string> sections{"calibration", "reward", "centering", "control",
                                       "safety",      "link",   "limits",    "devices"};
  for (auto&& [k, v] : root) {
    if (!sections.count(std::string(k.str())))
      throw ConfigError(
          std::string(src) + ": [" + std::string(k.str()) +
          "] is not a known section; known: calibration, reward, centering, control, safety, link, limits, devices");
  }
  TomlSection cal(root, "calibration", src);
  cal.real("linear_m_per_count", c.calibration.linear_m_per_count, 0.0, 1e-3, true);
  cal.integer("rotary_counts_per_rev", c.calibration.rotary_counts_per_rev, 4, 1 << 24);
  cal.real("loadcell_N_per_count", c.calibration.loadcell_N_per_count, -1.0, 1.0);
  cal.real("loadcell_tare_counts", c.calibration.loadcell_tare_counts, -8388608.0, 8388607.0);
  cal.integer("tare_samples", c.calibration.tare_samples, 1, 100000);
  cal.real("tare_rest_tolerance_m", c.calibration.tare_rest_tolerance_m, 0.0, 0.01, true);
  cal.real("effective_radius_m", c.calibration.effective_radius_m, 0.0, 5.0, true);
  cal.reject_unknown();

  TomlSection rew(root, "reward", src);
  rew.real("mass_kg", c.reward.mass_kg, 0.0, 1000.0, true);
  rew.real("min_work_J", c.reward.min_work_J, 0.0, 1.0, true);
  rew.reject_unknown();

  TomlSection cen(root, "centering", src);
  cen.real("stroke_m", c.centering.stroke_m, 0.0, 1.0, true);
  cen.real("stroke_tolerance_m", c.centering.stroke_tolerance_m, 0.0, 0.1, true);
  cen.real("speed_mps", c.centering.speed_mps, 0.0, 1.0, true);
  cen.real("torque_Nm", c.centering.torque_Nm, 0.0, 100.0, true);
  cen.real("speed_kp_Nms_per_rad", c.centering.speed_kp_Nms_per_rad, 0.0, 10.0, true);
  cen.real("speed_ki_Nm_per_rad", c.centering.speed_ki_Nm_per_rad, 0.0, 10.0);
  cen.real("reversal_hysteresis_m", c.centering.reversal_hysteresis_m, 0.0, 0.1, true);
  cen.real("timeout_s", c.centering.timeout_s, 0.0, 600.0, true);
  cen.real("settle_tolerance_m", c.centering.settle_tolerance_m, 0.0, 0.1, true);
  cen.real("settle_speed_mps", c.centering.settle_speed_mps, 0.0, 1.0, true);
  cen.real("settle_time_s", c.centering.settle_time_s, 0.0, 60.0);
  cen.reject_unknown();

  TomlSection ctl(root, "control", src);
  ctl.real("tick_period_s", c.control.tick_period_s, 1e-4, 0.01);
  ctl.real("kp_Nm_per_m", c.control.kp_Nm_per_m, 0.0, 1e5, true);
  ctl.real("kd_Nms_per_m", c.control.kd_Nms_per_m, 0.0, 1e4);
  ctl.real("kd_filter_hz", c.control.kd_filter_hz, 0.0, 500.0, true);
  ctl.real("ff_Nm_per_mps", c.control.ff_Nm_per_mps, -1e4, 1e4);
  ctl.real("ff_Nm_per_mps2", c.control.ff_Nm_per_mps2, -1e4, 1e4);
  ctl.real("torque_limit_Nm", c.control.torque_limit_Nm, 0.0, 100.0, true);  // and below the drive's range
  ctl.real("torque_rate_limit_Nm_per_s", c.control.torque_rate_limit_Nm_per_s, 0.0, 1e6, true);
  ctl.real("ramp_speed_mps", c.control.ramp_speed_mps, 0.0, 1.0, true);
  ctl.reject_unknown();

  TomlSection saf(root, "safety", src);
  saf.real("travel_limit_m", c.safety.travel_limit_m, 0.0, 1.0, true);
  saf.real("speed_limit_mps", c.safety.speed_limit_mps, 0.0, 20.0, true);
  saf.real("saturation_max_s", c.safety.saturation_max_s, 0.0, 60.0, true);
  saf.integer("lost_samples_limit", c.safety.lost_samples_limit, 1, 1000);
  saf.real("heartbeat_timeout_s", c.safety.heartbeat_timeout_s, 0.0, 60.0, true);
  saf.real("host_watchdog_s", c.safety.host_watchdog_s, 0.0, 3600.0, true);
  saf.real("linear_jump_m", c.safety.linear_jump_m, 0.0, 1.0, true);
  saf.real("rotary_jump_rad", c.safety.rotary_jump_rad, 0.0, 10.0, true);
  saf.real("loadcell_limit_N", c.safety.loadcell_limit_N, 0.0, 1e5, true);
  saf.reject_unknown();

  TomlSection lnk(root, "link", src);
  lnk.real("status_rate_hz", c.link.status_rate_hz, 1.0, 1000.0);
  lnk.boolean("raw_samples", c.link.raw_samples);
  lnk.path("key_file", c.link.key_file);
  lnk.boolean("allow_unsigned", c.link.allow_unsigned);
  lnk.reject_unknown();

  TomlSection lim(root, "limits", src);
  lim.real("max_amplitude_m", c.limits.max_amplitude_m, 0.0, 1.0, true);
  lim.real("max_speed_mps", c.limits.max_speed_mps, 0.0, 20.0, true);
  lim.real("max_accel_mps2", c.limits.max_accel_mps2, 0.0, 1e4, true);
  lim.real("min_period_s", c.limits.min_period_s, 0.01, 100.0);
  lim.real("max_period_s", c.limits.max_period_s, 0.01, 100.0);
  lim.reject_unknown();
  read_devices(root, src, c.devices);
}

}  // namespace

void validate_config(const RigConfig& c) {
  auto need = [](bool ok, const std::string& msg) {
    if (!ok) throw ConfigError(msg);
  };
  const double R = 0.5 * c.centering.stroke_m;
  need(c.limits.max_amplitude_m < R, "limits.max_amplitude_m = " + num(c.limits.max_amplitude_m) +
                                         " must be below half the stroke (centering.stroke_m / 2 = " + num(R) +
                                         "): the crank cannot pass its dead points under position control");
  need(c.safety.travel_limit_m > c.limits.max_amplitude_m,
       "safety.travel_limit_m = " + num(c.safety.travel_limit_m) + " must exceed limits.max_amplitude_m = " +
           num(c.limits.max_amplitude_m) + " or every full-amplitude policy would fault");
  need(c.safety.speed_limit_mps > c.limits.max_speed_mps,
       "safety.speed_limit_mps = " + num(c.safety.speed_limit_mps) +
           " must exceed limits.max_speed_mps = " + num(c.limits.max_speed_mps));
  need(c.limits.min_period_s <= c.limits.max_period_s,
       "limits.min_period_s = " + num(c.limits.min_period_s) +
           " must not exceed limits.max_period_s = " + num(c.limits.max_period_s));
  need(c.limits.min_period_s >= 10.0 * c.control.tick_period_s, "limits.min_period_s = " + num(c.limits.min_period_s) +
                                                                    " must be at least 10 control ticks (" +
                                                                    num(10.0 * c.control.tick_period_s) + " s)");
  need(c.centering.torque_Nm < c.control.torque_limit_Nm,
       "centering.torque_Nm = " + num(c.centering.torque_Nm) +
           " must be below control.torque_limit_Nm = " + num(c.control.torque_limit_Nm));
  need(c.centering.stroke_tolerance_m < 0.5 * c.centering.stroke_m,
       "centering.stroke_tolerance_m = " + num(c.centering.stroke_tolerance_m) +
           " must be below half of centering.stroke_m");
  need(c.centering.reversal_hysteresis_m < 0.25 * c.centering.stroke_m,
       "centering.reversal_hysteresis_m = " + num(c.centering.reversal_hysteresis_m) +
           " must be below a quarter of centering.stroke_m");
  need(c.calibration.loadcell_N_per_count != 0.0,
       "calibration.loadcell_N_per_count must not be 0 (the sign may be negative)");
  validate_devices(c.devices, c.control.torque_limit_Nm);
}

RigConfig parse_config(std::string_view toml_text, std::string_view source) {
  const toml::table root = parse_toml(toml_text, source);
  RigConfig cfg;
  read_all(root, source, cfg);
  try {
    validate_config(cfg);
  } catch (const ConfigError& e) {  // cross-field checks name the file too (found by fuzz_rig_config)
    throw ConfigError(std::string(source) + ": " + e.what());
  }
  return cfg;
}

RigConfig load_config(const std::string& path) {
  RigConfig cfg = parse_config(read_config_file(path, "firmware/config/rig.toml"), path);
  // A relative key file is next to the config (e.g. /etc/heave/rig.key), not wherever the rig starts.
  if (!cfg.link.key_file.empty() && cfg.link.key_file.front() != '/') {
    const std::size_t slash = path.rfind('/');
    if (slash != std::string::npos) cfg.link.key_file = path.substr(0, slash + 1) + cfg.link.key_file;
  }
  return cfg;
}

}  // namespace heave::rig
