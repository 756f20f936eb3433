// Learn config: TOML in, validated LearnConfig out, and back to TOML for the run directory.
#include "heave/session/config.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "heave/config/toml_section.hpp"
#include "heave/learning/weight_perturbation.hpp"

namespace heave::session {

using config::parse_toml;
using config::read_config_file;
using config::TomlSection;
namespace {

[[noreturn]] void fail(std::string_view source, const std::string& key, const std::string& what) {
  throw ConfigError(std::string(source) + ": " + key + ": " + what);
}

void read_policy(TomlSection&& sec, std::string_view src, PolicyConfig& p) {
  if (!sec.present()) return;
  const toml::table& t = *sec.table();
  sec.real("period_s", p.period_s)
      .real("amplitude_m", p.amplitude_m)
      .real("max_amplitude_m", p.limits.max_amplitude_m)
      .real("max_speed_mps", p.limits.max_speed_mps)
      .real("max_accel_mps2", p.limits.max_accel_mps2)
      .also("start")
      .also("params")
      .reject_unknown();
  if (t.contains("start") && t.contains("params"))
    fail(src, "policy", "give either start = \"sine|square|triangle\" or params = [5 numbers], not both");
  if (t.contains("start")) {
    sec.string("start", p.start_name);
    const auto preset = parse_preset(p.start_name);
    if (!preset)
      fail(src, "policy.start", "'" + p.start_name + "' is not a preset (expected sine, square or triangle)");
    p.start = Waveform::preset_params(*preset);
  }
  if (const toml::node* n = t.get("params")) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != Waveform::kNumParams)
      fail(src, "policy.params", "expected an array of exactly 5 numbers (knots 1..5)");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const auto v = (*a)[i].value<double>();
      if (!v || !std::isfinite(*v))
        fail(src, "policy.params", "element " + std::to_string(i) + " is not a finite number");
      p.start[i] = *v;
    }
    p.start_name = "custom";
  }
}

void read_knots(const toml::table& t, std::string_view src, const char* key, Waveform::Params& out) {
  const toml::node* n = t.get(key);
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || a->size() != Waveform::kNumParams)
    fail(src, std::string("prior.") + key, "expected an array of exactly 5 numbers (one per knot)");
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto v = (*a)[i].value<double>();
    if (!v || !std::isfinite(*v))
      fail(src, std::string("prior.") + key, "element " + std::to_string(i) + " is not a finite number");
    out[i] = *v;
  }
}

void read_prior(TomlSection&& sec, std::string_view src, PriorConfig& p) {
  if (!sec.present()) return;
  const toml::table& t = *sec.table();
  sec.path("path", p.path)
      .real("trust_trials", p.trust_trials)
      .real("offset_knots", p.offset_knots)
      .real("model_reward", p.model_reward)
      .also("gradient")
      .also("curvature")
      .reject_unknown();
  p.solved = t.contains("gradient") || t.contains("curvature") || t.contains("model_reward");
  if (!p.solved) return;
  if (!t.contains("gradient") || !t.contains("curvature") || !t.contains("model_reward"))
    fail(src, "prior",
         "the solved prior needs model_reward, gradient and curvature together (heave writes them; "
         "by hand give only path)");
  read_knots(t, src, "gradient", p.gradient);
  read_knots(t, src, "curvature", p.curvature);
}

void read_trial(TomlSection&& sec, std::string_view src, TrialConfig& c) {
  std::string mode;
  sec.integer("flaps_per_trial", c.flaps_per_trial)
      .integer("settle_flaps", c.settle_flaps)
      .real("transient_weight", c.transient_weight)
      .string("transient", mode)
      .reject_unknown();
  if (mode.empty()) return;
  if (mode == "use")
    c.transient = TransientMode::Use;
  else if (mode == "downweight")
    c.transient = TransientMode::DownWeight;
  else if (mode == "skip")
    c.transient = TransientMode::Skip;
  else
    fail(src, "trial.transient", "'" + mode + "' (expected use, downweight or skip)");
}

}  // namespace

std::string_view transient_mode_name(TransientMode m) {
  switch (m) {
    case TransientMode::Use:
      return "use";
    case TransientMode::DownWeight:
      return "downweight";
    case TransientMode::Skip:
      return "skip";
  }
  return "use";
}

int LearnConfig::flaps_per_candidate() const {
  const int settle = trial.transient == TransientMode::Skip ? std::max(1, trial.settle_flaps) : trial.settle_flaps;
  return settle + trial.flaps_per_trial;
}

LearnConfig parse_config(std::string_view text, std::string_view src) {
  const toml::table root = parse_toml(text, src);
  LearnConfig c;
  TomlSection(root, "", src)
      .integer("run_id", c.run_id)
      .also("policy")
      .also("trial")
      .also("learner")
      .also("priming")
      .also("stop")
      .also("link")
      .also("log")
      .also("prior")
      .reject_unknown();
  read_policy(TomlSection(root, "policy", src), src, c.policy);
  read_trial(TomlSection(root, "trial", src), src, c.trial);
  auto& l = c.learner;
  TomlSection(root, "learner", src)
      .string("sampler", l.sampler)
      .boolean("reshape", l.reshape)
      .real("sigma", l.sigma)
      .real("learning_rate", l.learning_rate)
      .boolean("relative_step", l.relative_step)
      .real("max_step", l.max_step)
      .string("baseline", l.baseline)
      .real("baseline_decay", l.baseline_decay)
      .real("knot_bound", l.knot_bound)
      .integer("seed", l.seed)
      .reject_unknown();
  auto& pr = c.priming;
  TomlSection(root, "priming", src)
      .integer("max_flaps", pr.max_flaps)
      .integer("min_flaps", pr.min_flaps)
      .integer("window_flaps", pr.window_flaps)
      .real("tolerance", pr.tolerance)
      .reject_unknown();
  TomlSection(root, "stop", src)
      .integer("max_flaps", c.stop.max_flaps)
      .integer("convergence_window", c.stop.convergence_window)
      .real("convergence_tol", c.stop.convergence_tol)
      .reject_unknown();
  auto& k = c.link;
  TomlSection(root, "link", src)
      .string("lcm_url", k.lcm_url)
      .string("policy_channel", k.policy_channel)
      .string("command_channel", k.command_channel)
      .string("trial_channel", k.trial_channel)
      .string("status_channel", k.status_channel)
      .string("raw_channel", k.raw_channel)
      .real("heartbeat_s", k.heartbeat_s)
      .real("rig_timeout_s", k.rig_timeout_s)
      .real("trial_timeout_s", k.trial_timeout_s)
      .real("center_timeout_s", k.center_timeout_s)
      .integer("max_fault_clears", k.max_fault_clears)
      .string("key_file", k.key_file)
      .reject_unknown();
  TomlSection(root, "log", src)
      .boolean("raw", c.log.raw)
      .integer("raw_every_flaps", c.log.raw_every_flaps)
      .integer("raw_after_start_flaps", c.log.raw_after_start_flaps)
      .reject_unknown();
  read_prior(TomlSection(root, "prior", src), src, c.prior);
  try {
    validate(c);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string(src) + ": " + e.what());
  }
  return c;
}

LearnConfig load_config(const std::string& path) {
  return parse_config(read_config_file(path, "host/config/learn.toml"), path);
}

void validate(const LearnConfig& c) {
  auto need = [](bool ok, const std::string& key, const std::string& what) {
    if (!ok) throw ConfigError(key + ": " + what);
  };
  const Waveform w(c.policy.start, c.policy.period_s, c.policy.amplitude_m);
  const auto v = w.validate(c.policy.limits);
  if (!v.empty()) throw ConfigError("policy: the start waveform cannot run: " + v.front().message);
  need(c.trial.flaps_per_trial >= 1 && c.trial.flaps_per_trial <= 1000, "trial.flaps_per_trial",
       std::to_string(c.trial.flaps_per_trial) + " (expected 1..1000)");
  need(c.trial.settle_flaps >= 0 && c.trial.settle_flaps <= 1000, "trial.settle_flaps",
       std::to_string(c.trial.settle_flaps) + " (expected 0..1000)");
  need(c.trial.transient_weight > 0.0 && c.trial.transient_weight < 1.0, "trial.transient_weight",
       std::to_string(c.trial.transient_weight) + " (expected a weight in (0, 1))");
  need(c.learner.sampler == "gaussian" || c.learner.sampler == "shell", "learner.sampler",
       "'" + c.learner.sampler + "' (expected gaussian or shell; reshape = true reshapes either)");
  need(std::isfinite(c.learner.sigma) && c.learner.sigma > 0.0 && c.learner.sigma < 1.0, "learner.sigma",
       std::to_string(c.learner.sigma) + " (expected 0 < sigma < 1, relative to the mean's norm)");
  need(std::isfinite(c.learner.learning_rate) && c.learner.learning_rate > 0.0, "learner.learning_rate",
       std::to_string(c.learner.learning_rate) + " (expected > 0)");
  need(std::isfinite(c.learner.max_step) && c.learner.max_step >= 0.0, "learner.max_step",
       std::to_string(c.learner.max_step) + " (expected >= 0 perturbations per update; 0 = no cap)");
  try {
    heave::learning::parse_baseline_mode(c.learner.baseline);
  } catch (const std::invalid_argument& e) {
    need(false, "learner.baseline", e.what());
  }
  need(c.learner.baseline_decay >= 0.0 && c.learner.baseline_decay < 1.0, "learner.baseline_decay",
       std::to_string(c.learner.baseline_decay) + " (expected 0 <= decay < 1)");
  need(std::isfinite(c.learner.knot_bound) && c.learner.knot_bound >= 1.0, "learner.knot_bound",
       std::to_string(c.learner.knot_bound) + " (expected >= 1: the start's peak knot is 1)");
  try {
    check_priming(c.priming);
  } catch (const std::invalid_argument& e) {
    need(false, "priming", e.what());
  }
  need(c.stop.max_flaps >= 1, "stop.max_flaps", std::to_string(c.stop.max_flaps) + " (expected >= 1)");
  // Bounded so the session's state (two windows of rewards) has a size fixed by the config.
  need(c.stop.convergence_window >= 0 && c.stop.convergence_window <= kMaxConvergenceWindow, "stop.convergence_window",
       std::to_string(c.stop.convergence_window) + " (expected 0..10000 trials; 0 disables)");
  need(c.stop.convergence_tol > 0.0, "stop.convergence_tol", "expected > 0");
  need(c.link.heartbeat_s > 0.0 && c.link.rig_timeout_s > c.link.heartbeat_s, "link.heartbeat_s",
       "expected 0 < heartbeat_s < rig_timeout_s");
  need(c.link.trial_timeout_s > 0.0 && c.link.center_timeout_s > 0.0, "link.trial_timeout_s",
       "expected positive timeouts");
  need(c.link.max_fault_clears >= 0, "link.max_fault_clears", "expected >= 0");
  need(!c.link.lcm_url.empty(), "link.lcm_url", "empty (expected e.g. udpm://239.255.76.67:7667?ttl=0)");
  need(c.log.raw_every_flaps >= 0, "log.raw_every_flaps",
       std::to_string(c.log.raw_every_flaps) + " (expected >= 0: 1 keeps every period, 0 none)");
  need(c.log.raw_after_start_flaps >= 0, "log.raw_after_start_flaps",
       std::to_string(c.log.raw_after_start_flaps) + " (expected >= 0)");
  need(std::isfinite(c.prior.trust_trials) && c.prior.trust_trials > 0.0, "prior.trust_trials",
       std::to_string(c.prior.trust_trials) + " (expected > 0 trials: n0 of the weight 1/(1 + n/n0))");
  need(std::isfinite(c.prior.offset_knots) && c.prior.offset_knots >= 0.0, "prior.offset_knots",
       std::to_string(c.prior.offset_knots) + " (expected >= 0 knots)");
  need(!c.prior.solved || (std::isfinite(c.prior.model_reward) && c.prior.model_reward > 0.0), "prior.model_reward",
       std::to_string(c.prior.model_reward) + " (expected > 0: the model's optimum must move the plate forward)");
}

std::string to_toml(const LearnConfig& c) {
  toml::array start;
  for (double p : c.policy.start) start.push_back(p);
  toml::table root{
      {"run_id", c.run_id},
      {"policy", toml::table{{"period_s", c.policy.period_s},
                             {"amplitude_m", c.policy.amplitude_m},
                             {"params", start},
                             {"max_amplitude_m", c.policy.limits.max_amplitude_m},
                             {"max_speed_mps", c.policy.limits.max_speed_mps},
                             {"max_accel_mps2", c.policy.limits.max_accel_mps2}}},
      {"trial", toml::table{{"flaps_per_trial", c.trial.flaps_per_trial},
                            {"settle_flaps", c.trial.settle_flaps},
                            {"transient", std::string(transient_mode_name(c.trial.transient))},
                            {"transient_weight", c.trial.transient_weight}}},
      {"learner", toml::table{{"sampler", c.learner.sampler},
                              {"reshape", c.learner.reshape},
                              {"sigma", c.learner.sigma},
                              {"learning_rate", c.learner.learning_rate},
                              {"relative_step", c.learner.relative_step},
                              {"max_step", c.learner.max_step},
                              {"baseline", c.learner.baseline},
                              {"baseline_decay", c.learner.baseline_decay},
                              {"knot_bound", c.learner.knot_bound},
                              {"seed", static_cast<std::int64_t>(c.learner.seed)}}},
      {"priming", toml::table{{"max_flaps", c.priming.max_flaps},
                              {"min_flaps", c.priming.min_flaps},
                              {"window_flaps", c.priming.window_flaps},
                              {"tolerance", c.priming.tolerance}}},
      {"stop", toml::table{{"max_flaps", c.stop.max_flaps},
                           {"convergence_window", c.stop.convergence_window},
                           {"convergence_tol", c.stop.convergence_tol}}},
      {"link", toml::table{{"lcm_url", c.link.lcm_url},
                           {"policy_channel", c.link.policy_channel},
                           {"command_channel", c.link.command_channel},
                           {"trial_channel", c.link.trial_channel},
                           {"status_channel", c.link.status_channel},
                           {"raw_channel", c.link.raw_channel},
                           {"heartbeat_s", c.link.heartbeat_s},
                           {"rig_timeout_s", c.link.rig_timeout_s},
                           {"trial_timeout_s", c.link.trial_timeout_s},
                           {"center_timeout_s", c.link.center_timeout_s},
                           {"max_fault_clears", c.link.max_fault_clears},
                           {"key_file", c.link.key_file}}},  // the path only, never the key
      {"log", toml::table{{"raw", c.log.raw},
                          {"raw_every_flaps", c.log.raw_every_flaps},
                          {"raw_after_start_flaps", c.log.raw_after_start_flaps}}},
  };
  if (!c.prior.path.empty() || c.prior.solved) {
    toml::table prior{
        {"path", c.prior.path}, {"trust_trials", c.prior.trust_trials}, {"offset_knots", c.prior.offset_knots}};
    if (c.prior.solved) {
      toml::array g, h;
      for (double v : c.prior.gradient) g.push_back(v);
      for (double v : c.prior.curvature) h.push_back(v);
      prior.insert("model_reward", c.prior.model_reward);
      prior.insert("gradient", g);
      prior.insert("curvature", h);
    }
    root.insert("prior", prior);
  }
  std::ostringstream os;
  os << "# The configuration as run (written by heave; `heave learn --config` reads it back).\n" << root << "\n";
  return os.str();
}

}  // namespace heave::session
