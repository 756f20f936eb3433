// Weight perturbation with an ask/tell core (thesis §4.1, eq. 4.1), written for a reward to
// MAXIMISE: Δw = η (r − b) z, or by default its relative form Δw = η (r − b)/|b| z (below).
//
//   WeightPerturbation wp(config);                 // or WeightPerturbation::thesis_default(w0)
//   for (;;) {
//     Ask a = wp.ask();                             // a.policy = w + z (projected into bounds)
//     double r = run_trial(a.policy);
//     wp.tell(a, r);                                // applies the update
//     write_then_rename(path, wp.save());           // exact checkpoint
//   }
//   auto resumed = WeightPerturbation::restore(text);
//
// Baselines:
//  - Episodic (eq. 4.1): b is the reward of the unperturbed w. ask() alternates: an Ask with
//    kind == Nominal (z = 0, policy = w) and then one with kind == Perturbed. Telling a Nominal
//    sets b; telling a Perturbed applies Δw with the last nominal reward.
//  - Online (§2.2.3.1): every Ask is perturbed; b is a decaying exponential average of past
//    rewards, b ← γ b + (1 − γ) r after each update (the first reward only initialises b).
//  - Antithetic (not in the thesis; the pairing SPSA, ARS and PGPE use): asks come in pairs about
//    one centre c, kind Perturbed with z and then kind Mirrored with −z (both projected). Telling the
//    Mirrored one of a pair whose Perturbed reward is known applies Δw = η (r₊ − r₋)/2 · d with
//    d = (z₊ − z₋)/2 (z itself unless a bound clipped one side): the pair's own reward is the
//    baseline, so the lag and noise of the online average never enter Δw, and E[Δw] = η σ² ∇r per
//    update as in eq. 4.1 (a pair is two flaps, like an episodic update). baseline() is still the
//    online average of every reward, for reporting only. A Mirrored tell without its partner's
//    reward (dropped) moves nothing but that average and the counters.
// Relative step (relative_step = true, the default; docs/design.md §6.1): every update divides the
// reward difference by the magnitude of its baseline, Δw = η (r − b)/|b| z (online and episodic) and
// Δw = η (r₊ − r₋)/2 / |(r₊ + r₋)/2| · d (antithetic), so E[Δw] ≈ η σ² ∇ln r. The reward's scale is
// free (thesis §3.6: the m in eq. 3.3 is a choice, and the pitching wing's rewards are ~5x the rigid
// wing's), and an absolute step is proportional to it: one η was right for one wing only. Divided by
// |b|, multiplying every reward by k > 0 changes no step, so one configuration serves every wing, as
// the thesis used one. If |b| < kMinRelativeBaseline the update is skipped (w stays, the online
// average still takes the reward): a baseline that small means no reward to speak of (the plate made
// no work or no progress), and dividing by a floor would turn noise into an arbitrarily large step.
// The gradient estimate sees the same units (the regression fits r/|b|), so reshaping is scale-free too.
// relative_step = false is eq. 4.1 as written, for rewards that cross zero (a cost's negative).
// Feasible set (set_feasible; docs/design.md §6.1): a constraint the box cannot express, such as the
// rig's limits on the waveform's peak speed. An update that would move w out of it is halved until w
// lands inside (at most kMaxFeasibleHalvings times; else w stays where it was), so the mean never
// leaves the set and the draws about it stay runnable. The gradient estimate still sees the whole
// update: what the trial measured does not change because the step was shortened. The predicate is
// not state (save() does not write it): the owner sets it again after restore().
// Step cap (max_step; docs/design.md §6.1): one update moves w at most max_step times the
// perturbation it ran, |Δw| ≤ max_step |z| (for a pair, |d|): the factor η (r − b)/|b| is clamped
// to ±max_step. The update extrapolates a first-order expansion of the reward (eq. 4.2) that the trial
// only sampled out to |z|, and a reward far from its baseline (an online average lagging a moving
// mean, turbulence, a kink of the landscape where two knots tie for the peak) would otherwise step
// several radii on one flap's evidence: on the rigid wing's kink at its optimum both w + z and
// w − 2.2 z are worse, so η = 4.4 walked the mean off it. 0 (this struct's default, and
// thesis_default()'s) is eq. 4.1 as written, as the thesis ran it and the reproductions and peer
// benchmarks run it. heave learn's default, kDefaultMaxStep = 0.5 (half a perturbation), binds
// where |r − b|/|b| > 0.5/η ≈ 11 %; it is the smallest cap of 0.25, 0.5, 1 and 2 that does not slow
// the climb from the smoothed square, and it holds the optimum best of those that do not
// (docs/benchmarks.md, "The step cap"). The estimate sees the capped step.
// withdraw(ask) forgets an Ask that will never run (the host refused it): in antithetic mode a
// withdrawn Perturbed ask takes its mirror with it, so the next ask starts a new pair.
// Several asks may be outstanding (a session pipelines one period ahead): each tell uses its own
// z and moves the current w. Bounds are enforced by projection (clamping) of both w + z and w;
// the Ask's z is the perturbation actually applied (policy − w at ask time).
//
// Reshaping: samplers "reshaped" and "reshaped-shell" receive the gradient estimate after every
// perturbed tell from the (first_reshaped_trial − 1)-th on, so without pipelining the first
// reshaped draw is perturbed trial `first_reshaped_trial` (1-based; the thesis begins on the
// eighth, §4.3.1.2 / Fig. 4-2).
//
// Model prior (docs/design.md §6.5; `heave learn --prior`): a gradient a calibrated model gives at the
// start, in the estimate's units (E[Σ⁻¹Δw] = η ∇r/|b| with relative_step, else η ∇r; sign
// irrelevant). With it a reshaping sampler is reshaped from the first draw, not after the warm-up,
// and after n perturbed trials it gets the per-axis blend √(λ p²/‖p‖² + (1 − λ) m²/‖m‖²) of the
// prior p and the learner's own estimate m (left out until it is ready), λ = 1/(1 + n/n0): the prior
// counts as n0 trials' worth of evidence, so by n = n0 the two weigh the same and the learner's own
// estimate takes over. Shares of each one's squared norm, because reshaping (eq. 4.16) sees only the
// shape of g_i² and the two differ in scale by orders of magnitude; squares, because the signs of a
// magnitude prior and a signed estimate must not cancel.
//
// thesis_default() (the setting of chapter 5: 5 spline knots, shell sampling reshaped from the
// 8th trial, online baseline, one flap per trial):
//   sigma = 0.05        perturbation scale per knot, for knots of order 1 (another component
//                       normalises the knots; their scale carries no meaning, only the shape)
//   learning_rate = 4.4 η of the relative step: the thesis' absolute η_abs = 2.0 (rewards of order 1
//                       varying by ~10 % across nearby policies: E[Δw] = η_abs σ² ∇r, so a reward
//                       slope of 1 per unit knot moves w by 0.005/trial) re-expressed at the reference
//                       reward r_ref = 2.2, the rigid wing's typical reward at T = 1 s, A = 0.05 m
//                       (docs/sim.md §4: 2.09 for the sine, 2.25 the triangle, when the relative step
//                       replaced the absolute one; r_ref fixes the step's size, not a plant's
//                       numbers, so it stays when the plant is recalibrated). The relative step
//                       η_rel (r − b)/|b| z equals the absolute η_abs (r − b) z where |b| = r_ref,
//                       so η_rel = η_abs · r_ref = 2.0 · 2.2 = 4.4: at the rigid wing's rewards the
//                       steps are today's, and on a wing whose rewards are k× those they are the
//                       same steps, not k× them. With relative_step = false, 2.0 is the thesis' η.
//   relative_step = true the step in units of |b| (above): one η for every wing, as the thesis ran
//                       one learner on all of them (§5.1.1)
//   baseline_decay = 0.8 γ: the baseline forgets a trial's reward with time constant ~5 trials
//   momentum_decay = 0.9 β of the momentum gradient estimate (averages ~10 trials: a single
//                       trial's gradient sample is too noisy to steer the shape)
//   floor_fraction = 0.05 each reshaped σ_i² ≥ 5 % of the isotropic share C/N
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "heave/learning/gradient_estimate.hpp"
#include "heave/learning/random.hpp"
#include "heave/learning/sampler.hpp"

namespace heave::learning {

enum class BaselineMode { Episodic, Online, Antithetic };
enum class SamplerKind { Gaussian, Shell, ReshapedGaussian, ReshapedShell };
enum class EstimateKind { Momentum, Regression };

// The thesis' η (eq. 4.1, absolute step) and the reward at which the relative step equals it; the
// default relative η is their product (see thesis_default() above).
inline constexpr double kThesisAbsoluteLearningRate = 2.0;
inline constexpr double kRelativeStepReferenceReward = 2.2;
// Below this |baseline| a relative update is skipped (see "Relative step" above). Rewards here are
// of order 1-13 (the inverse cost of transport), so only a plate that did nothing gets near it.
inline constexpr double kMinRelativeBaseline = 1e-9;
// Halvings of an update that would leave the feasible set before it is dropped: 2^-8 of a step is
// below the sampling scale σ for any step the learning rate makes (see "Feasible set" above).
inline constexpr int kMaxFeasibleHalvings = 8;
// heave learn's max_step (see "Step cap" above): half a perturbation's radius.
inline constexpr double kDefaultMaxStep = 0.5;
// n0 of the model prior's weight (see "Model prior" above): as much evidence as 20 trials, about two
// momentum time constants (β = 0.9), after which the learner's own estimate is steady.
inline constexpr double kDefaultPriorTrials = 20.0;

struct WeightPerturbationConfig {
  Eigen::VectorXd initial;       // w₀ (its size is N)
  Eigen::VectorXd lower, upper;  // bounds on w (empty = unbounded; else size N, lower ≤ upper)
  double sigma = 0.05;           // σ of the (matching) isotropic Gaussian
  // η > 0: per unit of relative advantage (r − b)/|b| with relative_step, else per unit of reward.
  double learning_rate = kThesisAbsoluteLearningRate * kRelativeStepReferenceReward;
  bool relative_step = true;  // Δw = η (r − b)/|b| z; false: η (r − b) z (eq. 4.1 as written)
  double max_step = 0.0;      // |Δw| ≤ max_step |z| (step cap above); 0 = uncapped, eq. 4.1
  BaselineMode baseline = BaselineMode::Online;
  double baseline_decay = 0.8;  // γ in [0, 1) (online mode)
  SamplerKind sampler = SamplerKind::ReshapedShell;
  double floor_fraction = 0.05;  // reshaping floor, fraction of C/N, in [0, 1]
  std::size_t max_reshape_dims = 20;
  std::size_t first_reshaped_trial = 8;  // 1-based trial of the first reshaped draw (≥ 2)
  EstimateKind estimate = EstimateKind::Momentum;
  double momentum_decay = 0.9;        // β in [0, 1)
  std::size_t regression_window = 0;  // 0 = 4N
  RobustLoss regression_loss = RobustLoss::Huber;
  std::uint64_t seed = 1;
  Eigen::VectorXd prior_gradient;             // the model prior p (above); empty = none, else size N, finite
  double prior_trials = kDefaultPriorTrials;  // n0 > 0 of the prior's weight 1/(1 + n/n0)
};

struct Ask {
  enum class Kind { Nominal, Perturbed, Mirrored };  // Mirrored: the −z partner (antithetic)
  Kind kind = Kind::Perturbed;
  std::uint64_t trial = 0;  // 0-based index of this ask
  Eigen::VectorXd z;        // perturbation applied (zero for Nominal)
  Eigen::VectorXd policy;   // w + z, within bounds: the parameters to run
};

class WeightPerturbation {
 public:
  // True when the parameters may be the mean (see "Feasible set" above).
  using Feasible = std::function<bool(const Eigen::VectorXd&)>;

  explicit WeightPerturbation(WeightPerturbationConfig config);  // throws std::invalid_argument
  static WeightPerturbationConfig thesis_default(const Eigen::VectorXd& initial);
  WeightPerturbation(const WeightPerturbation& other);
  WeightPerturbation& operator=(const WeightPerturbation& other);
  WeightPerturbation(WeightPerturbation&&) noexcept = default;
  WeightPerturbation& operator=(WeightPerturbation&&) noexcept = default;
  ~WeightPerturbation() = default;

  Ask ask();
  // Throws std::invalid_argument on a non-finite reward, a weight outside (0, 1], a wrong-size Ask,
  // or (episodic) a perturbed tell before any nominal reward. `weight` < 1 trusts the trial less (a
  // transient flap): online and episodic tell b + weight (r − b) in place of r once a baseline
  // exists; antithetic scales the pair's update by the smaller of its two weights. Returns the
  // reward the learner used (r, or the shrunk b + weight (r − b)).
  double tell(const Ask& ask, double reward, double weight = 1.0);
  void withdraw(const Ask& ask);
  // An empty predicate (the default) lets w go anywhere inside the box.
  void set_feasible(Feasible feasible) { feasible_ = std::move(feasible); }
  std::uint64_t shortened_updates() const { return shortened_; }  // halved to stay feasible (not saved)
  std::uint64_t dropped_updates() const { return dropped_; }      // left w where it was (not saved)
  std::uint64_t capped_updates() const { return capped_; }        // clamped to max_step (not saved)

  const Eigen::VectorXd& mean() const { return w_; }
  double baseline() const { return baseline_; }
  bool has_baseline() const { return has_baseline_; }
  std::uint64_t asks() const { return asks_; }
  std::uint64_t tells() const { return tells_; }
  std::uint64_t updates() const { return updates_; }  // tells that moved w (online: all but the first)
  const Sampler& sampler() const { return *sampler_; }
  const GradientEstimate& estimate() const { return *estimate_; }
  // The model prior's weight λ after `perturbed_tells` trials (0 without a prior).
  double prior_weight(std::uint64_t perturbed_tells) const;
  const WeightPerturbationConfig& config() const { return config_; }

  // Exact text state (config, w, baseline, counters, RNG, sampler and estimate state); restore()
  // gives a learner whose future asks and updates are bit-identical.
  std::string save() const;
  static WeightPerturbation restore(const std::string& text);
  // save() written to `path` via a temporary file and rename(2), so a crash never leaves half a file.
  void save_file(const std::filesystem::path& path) const;
  static WeightPerturbation restore_file(const std::filesystem::path& path);

 private:
  void project(Eigen::Ref<Eigen::VectorXd> v) const;
  Ask ask_mirrored();
  void tell_antithetic(const Ask& ask, double reward, double weight);
  double step_unit(double reference) const;  // what a reward difference is divided by; 0 = skip
  void apply_update(const Eigen::VectorXd& z, double advantage, double observed);
  void keep_feasible();  // after w += Δw: shorten or drop a step that left the feasible set
  void after_update(const Eigen::VectorXd& z, double observed, const Eigen::VectorXd& update);
  bool reshaping() const;
  void reshape_with_prior(std::uint64_t perturbed_tells);  // the blend of "Model prior" above

  WeightPerturbationConfig config_;
  Eigen::VectorXd w_;
  Rng rng_;
  std::unique_ptr<Sampler> sampler_;
  std::unique_ptr<GradientEstimate> estimate_;
  double baseline_ = 0.0;
  bool has_baseline_ = false;
  std::uint64_t asks_ = 0;
  std::uint64_t tells_ = 0;
  std::uint64_t updates_ = 0;
  // Antithetic pairing (state, saved): the pair being asked and the told Perturbed partner.
  bool mirror_due_ = false;       // the next ask is the Mirrored partner of pair_trial_
  std::uint64_t pair_trial_ = 0;  // trial of the pair's Perturbed ask
  Eigen::VectorXd pair_centre_, pair_z_;
  bool partner_told_ = false;  // partner_reward_/partner_z_ hold partner_trial_'s tell
  std::uint64_t partner_trial_ = 0;
  double partner_reward_ = 0.0;
  double partner_weight_ = 1.0;
  Eigen::VectorXd partner_z_;
  Eigen::VectorXd update_, scaled_update_, direction_;      // per-tell scratch (not state): Δw, Σ⁻¹Δw, d
  Eigen::VectorXd previous_;                                // scratch: w before the update
  Eigen::VectorXd blend_;                                   // scratch: the prior's blend (reshape_with_prior)
  Feasible feasible_;                                       // not state (above)
  std::uint64_t shortened_ = 0, dropped_ = 0, capped_ = 0;  // diagnostics, not state
};

std::string to_string(SamplerKind kind);
SamplerKind parse_sampler_kind(const std::string& text);  // "gaussian", "shell", "reshaped", "reshaped-shell"
// The kind a config names by its base distribution ("gaussian" or "shell") and whether it reshapes;
// throws std::invalid_argument for another base.
SamplerKind sampler_kind(const std::string& base, bool reshape);
std::string to_string(BaselineMode mode);
BaselineMode parse_baseline_mode(const std::string& text);  // "online", "episodic", "antithetic"
std::unique_ptr<Sampler> make_sampler(SamplerKind kind, std::size_t n, double sigma, double floor_fraction = 0.05,
                                      std::size_t max_dims = 20);

}  // namespace heave::learning
