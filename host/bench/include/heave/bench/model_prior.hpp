// The model prior (docs/design.md §6.5): what a calibrated plant file knows about the learner's
// problem before the first flap. Its noise-free optimum over the learner's own parameters (the five
// knots, peak-normalised, inside [-knot_bound, knot_bound] and the rig's waveform limits of
// [policy]), solved with NLopt's COBYLA (derivative-free, bounded, the limits as inequality
// constraints) within a stated evaluation budget, and the model's gradient and full Hessian there
// by central differences. `heave learn --prior` and `heave demo --prior` start the learner there
// and give its reshaping sampler the model's gradient and curvature from flap 1.
#pragma once

#include <string>

#include <Eigen/Core>

#include "heave/session/config.hpp"
#include "heave/sim/plant.hpp"

namespace heave::bench {

// Optimiser evaluations of the model's reward, shared by the starts (the config's start and the
// sine, triangle and square presets); each costs one steady_reward (14 simulated flaps, about 2 ms).
inline constexpr int kPriorMaxEvaluations = 400;
// Central-difference step [knots]: the learner's σ = 0.05, the scale its draws see the reward on.
// The waveform is scaled by its peak |z|, and the optimum sits where two knots tie for that peak, so
// the reward has a kink there (on the rigid plant its slope along knot 1 jumps from +2 to −13 per
// knot): a derivative at a finer scale than the draws' describes nothing the learner meets.
inline constexpr double kPriorDifferenceStep = 0.05;
// Constraints hold with this relative margin, so the optimum is a policy the host's check passes.
inline constexpr double kPriorLimitMargin = 1e-3;

struct PriorOptions {
  int max_evaluations = kPriorMaxEvaluations;
  double difference_step = kPriorDifferenceStep;
};

struct ModelPrior {
  Eigen::VectorXd optimum;    // the five knots, peak |knot| = 1 (the learner's w0)
  double reward = 0.0;        // the model's noise-free reward there
  double start_reward = 0.0;  // and at the config's start
  Eigen::VectorXd gradient;   // ∇r at the optimum, per unit knot
  Eigen::MatrixXd hessian;    // ∇²r there (symmetric)
  Eigen::VectorXd curvature;  // √((H²)_ii): how hard each knot bends the reward
  int optimiser_evaluations = 0;
  int difference_evaluations = 0;
  bool on_limit = false;  // a rig limit is active at the optimum (the gradient is not ~0 there)
};

// Throws heave::ConfigError when no start of the config is a policy the limits allow, or the
// model's reward is not positive at its optimum (it moves nothing: not a model of a tank).
ModelPrior solve_model_prior(const sim::PlantConfig& model, const session::LearnConfig& config,
                             const PriorOptions& options = {});

// The config a run with this prior runs: the start is the model's optimum ("prior") and [prior]'s
// solved part is filled (path names the model's file; trust_trials and offset_knots are kept).
void apply_prior(session::LearnConfig& config, const ModelPrior& prior, const std::string& path);

// `heave learn --prior` / `heave demo --prior`: reads the model's plant file at `path`, solves it for
// `config` and applies it (ConfigError naming the file when it cannot be read or solved).
ModelPrior prior_from_file(const std::string& path, session::LearnConfig& config);

// The whole prior as TOML (the run directory's prior.toml: optimum, rewards, gradient, Hessian).
std::string to_toml(const ModelPrior& prior, const std::string& path);

}  // namespace heave::bench
