#include "heave/rig/config.hpp"

#include <gtest/gtest.h>

namespace heave::rig {
namespace {

std::string error_of(const std::string& toml) {
  try {
    parse_config(toml, "test.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, TheDocumentedExampleLoadsAndMatchesTheDefaults) {
  const RigConfig c = load_config(std::string(HEAVE_RIG_CONFIG_DIR) + "/rig.toml");
  const RigConfig d;
  EXPECT_EQ(c.calibration.linear_m_per_count, d.calibration.linear_m_per_count);
  EXPECT_EQ(c.calibration.rotary_counts_per_rev, 5000);
  EXPECT_EQ(c.centering.stroke_m, d.centering.stroke_m);
  EXPECT_EQ(c.control.kp_Nm_per_m, d.control.kp_Nm_per_m);
  EXPECT_EQ(c.safety.lost_samples_limit, 20);
  EXPECT_EQ(c.limits.max_amplitude_m, d.limits.max_amplitude_m);
  EXPECT_EQ(c.link.raw_samples, true);
  EXPECT_NO_THROW(validate_config(d)) << "the built-in defaults are consistent";
}

// The example file spells out every default, and the calibration it carries is the rig of
// heave/common/rig_spec.hpp (the one heave-sim emulates): one definition, checked here.
TEST(Config, TheExampleIsTheDefaultsAndCarriesTheRigSpec) {
  const RigConfig c = load_config(std::string(HEAVE_RIG_CONFIG_DIR) + "/rig.toml");
  EXPECT_TRUE(c == RigConfig{}) << "firmware/config/rig.toml and RigConfig's defaults differ";
  EXPECT_EQ(c.control.tick_period_s, rig_spec::kTick_s);
  EXPECT_EQ(c.centering.stroke_m, rig_spec::kStroke_m);
  EXPECT_EQ(c.calibration.linear_m_per_count, rig_spec::kLinearEncoderCountM);
  EXPECT_EQ(c.calibration.rotary_counts_per_rev, rig_spec::kRotaryCountsPerRev);
  EXPECT_EQ(c.calibration.loadcell_N_per_count, 1.0 / rig_spec::kLoadCellCountsPerN);
  EXPECT_EQ(c.calibration.loadcell_tare_counts, double(rig_spec::kLoadCellOffsetCounts));
  EXPECT_EQ(c.calibration.effective_radius_m, rig_spec::kReferenceRadius_m);
  EXPECT_EQ(c.reward.mass_kg, rig_spec::kRewardMass_kg);
  EXPECT_LT(c.limits.max_amplitude_m, rig_spec::kYokeRadius_m);
  EXPECT_LT(c.safety.travel_limit_m, rig_spec::kYokeRadius_m);
  EXPECT_LT(c.safety.loadcell_limit_N, rig_spec::kLoadCellRange_N);
}

TEST(Config, ReadsValuesAndKeepsDefaultsForMissingKeys) {
  const RigConfig c = parse_config("[control]\nkp_Nm_per_m = 123.5\n[safety]\nlost_samples_limit = 7\n");
  EXPECT_EQ(c.control.kp_Nm_per_m, 123.5);
  EXPECT_EQ(c.safety.lost_samples_limit, 7);
  EXPECT_EQ(c.control.kd_Nms_per_m, RigConfig{}.control.kd_Nms_per_m);
}

TEST(Config, OutOfRangeNamesKeyValueAndRange) {
  const std::string e = error_of("[control]\nkp_Nm_per_m = -5.0\n");
  EXPECT_NE(e.find("test.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("control.kp_Nm_per_m"), std::string::npos) << e;
  EXPECT_NE(e.find("-5"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, 100000]"), std::string::npos) << e;
  EXPECT_NE(error_of("[safety]\nlost_samples_limit = 0\n").find("[1, 1000]"), std::string::npos);
  EXPECT_NE(error_of("[control]\ntorque_limit_Nm = 5.0\n").find("torque_limit_Nm"), std::string::npos);
  EXPECT_NE(error_of("[control]\nkp_Nm_per_m = nan\n").find("kp_Nm_per_m"), std::string::npos);
}

TEST(Config, WrongTypesUnknownKeysAndSectionsAreErrors) {
  EXPECT_NE(error_of("[safety]\nlost_samples_limit = 2.5\n").find("must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[control]\nkp_Nm_per_m = \"big\"\n").find("must be a number"), std::string::npos);
  const std::string typo = error_of("[control]\nkp_Nm_per_mm = 10.0\n");
  EXPECT_NE(typo.find("control.kp_Nm_per_mm is not a known key"), std::string::npos) << typo;
  EXPECT_NE(typo.find("kp_Nm_per_m"), std::string::npos) << "lists the known keys";
  EXPECT_NE(error_of("[contrl]\n").find("not a known section"), std::string::npos);
  EXPECT_NE(error_of("control = 3\n").find("must be a table"), std::string::npos);
  EXPECT_NE(error_of("[link]\nraw_samples = 1\n").find("true or false"), std::string::npos);
}

TEST(Config, SyntaxErrorsGiveTheLine) {
  const std::string e = error_of("[control]\nkp_Nm_per_m = = 3\n");
  EXPECT_NE(e.find("test.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax"), std::string::npos) << e;
}

TEST(Config, CrossFieldChecks) {
  EXPECT_NE(error_of("[limits]\nmax_amplitude_m = 0.07\n").find("half the stroke"), std::string::npos);
  EXPECT_NE(error_of("[safety]\ntravel_limit_m = 0.05\n").find("must exceed limits.max_amplitude_m"),
            std::string::npos);
  EXPECT_NE(error_of("[limits]\nmin_period_s = 5.0\nmax_period_s = 2.0\n").find("min_period_s"), std::string::npos);
  EXPECT_NE(error_of("[centering]\ntorque_Nm = 2.0\n").find("torque_limit_Nm"), std::string::npos);
}

TEST(Config, MissingFileSaysWhatToGive) {
  try {
    load_config("/nonexistent/rig.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.toml"), std::string::npos);
  }
}

}  // namespace
}  // namespace heave::rig
