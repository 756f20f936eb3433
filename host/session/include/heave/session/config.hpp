// The configuration of one learning run (`heave learn --config learn.toml`, `heave demo`).
// Defaults are the thesis setting (§5.1): 5 parameters, T = 1 s, fixed amplitude, shell sampling
// with reshaping, one flap per trial. host/config/learn.toml documents every key.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "heave/common/error.hpp"
#include "heave/common/waveform.hpp"
#include "heave/learning/weight_perturbation.hpp"
#include "heave/session/priming.hpp"

namespace heave::session {

// What to do with the first flap after a policy change (its wake has not settled, thesis §5.1.2).
enum class TransientMode { Use, DownWeight, Skip };
std::string_view transient_mode_name(TransientMode m);

struct PolicyConfig {
  double period_s = 1.0;
  double amplitude_m = 0.05;  // the rig's nominal run
  Waveform::Params start = Waveform::preset_params(Preset::Sine);
  std::string start_name = "sine";  // preset name or "custom"
  WaveformLimits limits;            // the host's own check; the rig has the last word
};

struct TrialConfig {
  int flaps_per_trial = 1;  // flaps averaged into one trial (thesis §4.3.2.1 used ~30)
  int settle_flaps = 0;     // flaps run and logged but not counted after each change
  TransientMode transient = TransientMode::Use;
  double transient_weight = 0.5;  // weight of a transient flap under DownWeight, in (0, 1)
};

struct LearnerConfig {
  std::string sampler = "shell";  // gaussian | shell
  bool reshape = true;            // reshape the shell/gaussian by the gradient estimate
  double sigma = 0.05;            // perturbation size per parameter, in units of the mean's norm
  // eta of eq. 4.1. With relative_step, per unit of the relative advantage (r - b)/|b|, so one value
  // serves every wing whatever its reward's scale: 4.4 = the thesis' 2.0 at the rigid wing's
  // reward 2.2 (weight_perturbation.hpp derives it). Without, per unit of reward (eq. 4.1 as written).
  double learning_rate = heave::learning::kThesisAbsoluteLearningRate * heave::learning::kRelativeStepReferenceReward;
  bool relative_step = true;
  // One update moves the mean at most this many times the perturbation it ran (weight_perturbation.hpp,
  // "Step cap"); 0 = no cap, eq. 4.1 as written.
  double max_step = heave::learning::kDefaultMaxStep;
  // b in eq. 4.1: online (decaying average of past rewards, the thesis' ch. 5), episodic (the
  // unperturbed mean's reward, every other trial) or antithetic (pairs w ± z, b = the partner's reward).
  std::string baseline = "online";
  double baseline_decay = 0.8;  // γ of the decaying average (online; antithetic reports it)
  double knot_bound = 1.5;      // |knot| of the mean bounded here, in units of the start's peak knot
  std::uint64_t seed = 1;
};

constexpr int kMaxConvergenceWindow = 10000;  // trials; the session keeps 2 windows of rewards

struct StopConfig {
  int max_flaps = 1000;            // flap budget: every flap the rig reports after priming counts
  int convergence_window = 0;      // trials in the moving average; 0 disables the convergence test
  double convergence_tol = 0.002;  // stop when the window's mean improved less than this, relative
};

struct LinkConfig {
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string policy_channel = "HEAVE_POLICY";
  std::string command_channel = "HEAVE_COMMAND";
  std::string trial_channel = "HEAVE_TRIAL";
  std::string status_channel = "HEAVE_STATUS";
  std::string raw_channel = "HEAVE_RAW";  // logged per [log] when the rig publishes it (heave-rig --raw)
  double heartbeat_s = 0.2;               // HEARTBEAT command period, keeps the rig's watchdog fed
  double rig_timeout_s = 5.0;             // no status for this long: the rig is gone, stop with an error
  double trial_timeout_s = 10.0;          // running but no trial for this long: stop with an error
  double center_timeout_s = 60.0;         // CENTER to READY
  int max_fault_clears = 3;               // faults cleared automatically before giving up
  std::string key_file;                   // HMAC key (hex, mode 600) to sign with; "" = unsigned (docs/hardening.md)
};

// Which of the rig's 1 kHz HEAVE_RAW samples the run keeps in events.lcmlog (docs/design.md §6.3).
// All of them would be ~0.48 GB an hour; the default keeps a day's run under 0.4 GB.
struct LogConfig {
  int raw_every_flaps = 50;       // keep every Nth period's samples; 1 = all, 0 = only after_start
  int raw_after_start_flaps = 5;  // and the first N periods after each START, with the ticks before them
  bool raw = true;                // false: keep no raw sample at all
};

// [prior] (docs/design.md §6.5): learning that starts from what a calibrated model knows. heave learn
// and heave demo solve the model (heave_bench's model_prior.hpp) before the first flap, start the
// mean at its optimum (policy.params) and fill the solved part; the run directory's config.toml
// keeps all of it, so a resume or a restart of the directory uses the same numbers.
inline constexpr double kDefaultPriorOffsetKnots = 0.1;
struct PriorConfig {
  std::string path;  // the model's plant file (heave sysid's fitted plant); "" = no prior
  // n0: the model's gradient weighs 1/(1 + n/n0) against the learner's own after n trials.
  double trust_trials = heave::learning::kDefaultPriorTrials;
  // s: the expected distance, per knot, of the tank's optimum from the model's. The gradient the
  // sampler gets is |g| + the Hessian's pull over that distance, √(g_i² + s² (H²)_ii): at an
  // interior optimum g = 0, and only the curvature says which knots the reward is sensitive to.
  double offset_knots = kDefaultPriorOffsetKnots;
  // Solved (written by heave; a config by hand leaves them out and gives path):
  bool solved = false;
  double model_reward = 0.0;     // the model's noise-free reward at its optimum (policy.params)
  Waveform::Params gradient{};   // ∇r of the model there, per unit knot
  Waveform::Params curvature{};  // √((H²)_ii) of its Hessian H there, per unit knot²
};

struct LearnConfig {
  std::int64_t run_id = 0;  // 0: chosen from the clock at start
  PolicyConfig policy;
  TrialConfig trial;
  LearnerConfig learner;
  PrimingConfig priming;  // the START policy until the plate's speed is steady (priming.hpp)
  StopConfig stop;
  LinkConfig link;
  LogConfig log;
  PriorConfig prior;

  // Flaps a candidate runs for: settle flaps (at least one under Skip) plus the counted ones.
  int flaps_per_candidate() const;
};

// Parses TOML text. Throws ConfigError naming the key, the bad value and what would be right.
using ConfigError = heave::ConfigError;
LearnConfig parse_config(std::string_view toml_text, std::string_view source_name = "config");
LearnConfig load_config(const std::string& path);
// The config as TOML (what the run directory stores as "the config as run").
std::string to_toml(const LearnConfig& config);
// Checks ranges; throws ConfigError. parse_config() calls it.
void validate(const LearnConfig& config);

}  // namespace heave::session
