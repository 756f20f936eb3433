// libFuzzer target: heave learn's TOML config loader (heave::session::parse_config) on arbitrary
// text, as fuzz_rig_config does for the rig's. Invariants: it either throws ConfigError with a
// message that names the source, or returns a config that passes validate(), has only finite
// numbers, a key_file without NUL, builds a learner without an argument error (the session gives
// the learner nothing validate() has not checked), and survives the run directory's round trip:
// to_toml() parses back to the same config (a resume reads the stored copy, docs/design.md §6.3).
// Any other exception escaping is a bug (heave learn would die with a message that names nothing).
#include <string>
#include <string_view>

#include "heave/learning/weight_perturbation.hpp"
#include "heave/session/config.hpp"
#include "heave/session/session.hpp"

#include "fuzz_common.hpp"

namespace {

using heave::session::LearnConfig;

void check_finite(const LearnConfig& c) {
  const double values[] = {c.policy.period_s,
                           c.policy.amplitude_m,
                           c.policy.limits.max_amplitude_m,
                           c.policy.limits.max_speed_mps,
                           c.policy.limits.max_accel_mps2,
                           c.policy.limits.min_period_s,
                           c.policy.limits.max_period_s,
                           c.trial.transient_weight,
                           c.learner.sigma,
                           c.learner.learning_rate,
                           c.learner.baseline_decay,
                           c.learner.knot_bound,
                           c.stop.convergence_tol,
                           c.link.heartbeat_s,
                           c.link.rig_timeout_s,
                           c.link.trial_timeout_s,
                           c.link.center_timeout_s};
  for (double v : values) HEAVE_FUZZ_CHECK(std::isfinite(v));
  for (double p : c.policy.start) HEAVE_FUZZ_CHECK(std::isfinite(p));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  LearnConfig cfg;
  try {
    cfg = heave::session::parse_config(text, "fuzz.toml");
  } catch (const heave::session::ConfigError& e) {
    const std::string what = e.what();
    HEAVE_FUZZ_CHECK(what.find("fuzz.toml") != std::string::npos);           // says which file
    HEAVE_FUZZ_CHECK(what.size() > std::string_view("fuzz.toml: ").size());  // and what is wrong
    return 0;
  }
  check_finite(cfg);
  heave::session::validate(cfg);  // must not throw: parse_config already ran it
  HEAVE_FUZZ_CHECK(cfg.stop.max_flaps > 0 && cfg.trial.flaps_per_trial >= 1 && cfg.flaps_per_candidate() >= 1);
  HEAVE_FUZZ_CHECK(cfg.policy.period_s > 0.0 && cfg.policy.amplitude_m > 0.0 && cfg.link.heartbeat_s > 0.0);
  HEAVE_FUZZ_CHECK(cfg.link.key_file.find('\0') == std::string::npos);
  // A validated config makes a learner: std::invalid_argument here would be the session's bug.
  const heave::learning::WeightPerturbation learner(heave::session::Session::learner_config(cfg));
  HEAVE_FUZZ_CHECK(learner.mean().allFinite());
  // The run directory stores to_toml(cfg) and a resume parses it: it must come back the same.
  const std::string stored = heave::session::to_toml(cfg);
  const LearnConfig again = heave::session::parse_config(stored, "config.toml");
  HEAVE_FUZZ_CHECK(heave::session::to_toml(again) == stored);
  return 0;
}
