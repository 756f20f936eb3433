#include "heave/learning/weight_perturbation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "heave/learning/gaussian_sampler.hpp"
#include "heave/learning/reshaped_gaussian.hpp"
#include "heave/learning/reshaped_shell.hpp"
#include "heave/learning/shell_sampler.hpp"

namespace heave::learning {
namespace {

void check_config(const WeightPerturbationConfig& c) {
  const auto n = c.initial.size();
  if (n == 0) throw std::invalid_argument("WeightPerturbation: initial parameters are empty (need N ≥ 1 values)");
  if (!c.initial.allFinite()) throw std::invalid_argument("WeightPerturbation: initial parameters are not all finite");
  if ((c.lower.size() != 0 && c.lower.size() != n) || (c.upper.size() != 0 && c.upper.size() != n))
    throw std::invalid_argument("WeightPerturbation: bounds must be empty or have N = " + std::to_string(n) +
                                " values");
  if (c.lower.size() == n && c.upper.size() == n && (c.lower.array() > c.upper.array()).any())
    throw std::invalid_argument("WeightPerturbation: a lower bound exceeds its upper bound");
  if (!(c.sigma > 0.0) || !std::isfinite(c.sigma))
    throw std::invalid_argument("WeightPerturbation: sigma = " + std::to_string(c.sigma) + " must be finite and > 0");
  if (!(c.learning_rate > 0.0) || !std::isfinite(c.learning_rate))
    throw std::invalid_argument("WeightPerturbation: learning rate = " + std::to_string(c.learning_rate) +
                                " must be finite and > 0");
  if (!(c.max_step >= 0.0) || !std::isfinite(c.max_step))
    throw std::invalid_argument("WeightPerturbation: max step = " + std::to_string(c.max_step) +
                                " must be finite and >= 0 (0 = no step cap)");
  if (!(c.baseline_decay >= 0.0 && c.baseline_decay < 1.0))
    throw std::invalid_argument("WeightPerturbation: baseline decay = " + std::to_string(c.baseline_decay) +
                                " must be in [0, 1)");
  if (c.first_reshaped_trial < 2)
    throw std::invalid_argument("WeightPerturbation: first reshaped trial must be ≥ 2 (the estimate needs a trial)");
  if (c.prior_gradient.size() != 0 && (c.prior_gradient.size() != n || !c.prior_gradient.allFinite()))
    throw std::invalid_argument("WeightPerturbation: the prior gradient must be empty or N = " + std::to_string(n) +
                                " finite values");
  if (!(c.prior_trials > 0.0) || !std::isfinite(c.prior_trials))
    throw std::invalid_argument("WeightPerturbation: prior trials n0 = " + std::to_string(c.prior_trials) +
                                " must be finite and > 0");
}

std::unique_ptr<GradientEstimate> make_estimate(const WeightPerturbationConfig& c) {
  const auto n = static_cast<std::size_t>(c.initial.size());
  if (c.estimate == EstimateKind::Momentum) return std::make_unique<MomentumEstimate>(n, c.momentum_decay);
  return std::make_unique<RegressionEstimate>(n, c.regression_window, c.regression_loss);
}

}  // namespace

std::string to_string(SamplerKind kind) {
  switch (kind) {
    case SamplerKind::Gaussian:
      return "gaussian";
    case SamplerKind::Shell:
      return "shell";
    case SamplerKind::ReshapedGaussian:
      return "reshaped";
    case SamplerKind::ReshapedShell:
      return "reshaped-shell";
  }
  return "?";
}

std::string to_string(BaselineMode mode) {
  switch (mode) {
    case BaselineMode::Episodic:
      return "episodic";
    case BaselineMode::Online:
      return "online";
    case BaselineMode::Antithetic:
      return "antithetic";
  }
  return "?";
}

BaselineMode parse_baseline_mode(const std::string& text) {
  for (auto m : {BaselineMode::Online, BaselineMode::Episodic, BaselineMode::Antithetic})
    if (text == to_string(m)) return m;
  throw std::invalid_argument("unknown baseline '" + text + "' (expected online, episodic or antithetic)");
}

SamplerKind parse_sampler_kind(const std::string& text) {
  for (auto k : {SamplerKind::Gaussian, SamplerKind::Shell, SamplerKind::ReshapedGaussian, SamplerKind::ReshapedShell})
    if (text == to_string(k)) return k;
  throw std::invalid_argument("unknown sampler '" + text + "' (expected gaussian, shell, reshaped or reshaped-shell)");
}

SamplerKind sampler_kind(const std::string& base, bool reshape) {
  if (base == to_string(SamplerKind::Gaussian)) return reshape ? SamplerKind::ReshapedGaussian : SamplerKind::Gaussian;
  if (base == to_string(SamplerKind::Shell)) return reshape ? SamplerKind::ReshapedShell : SamplerKind::Shell;
  throw std::invalid_argument("unknown sampler '" + base +
                              "' (expected gaussian or shell; reshape = true reshapes either)");
}

std::unique_ptr<Sampler> make_sampler(SamplerKind kind, std::size_t n, double sigma, double floor_fraction,
                                      std::size_t max_dims) {
  switch (kind) {
    case SamplerKind::Gaussian:
      return std::make_unique<GaussianSampler>(n, sigma);
    case SamplerKind::Shell:
      return std::make_unique<ShellSampler>(n, sigma);
    case SamplerKind::ReshapedGaussian:
      return std::make_unique<ReshapedGaussian>(n, sigma, floor_fraction, max_dims);
    case SamplerKind::ReshapedShell:
      return std::make_unique<ReshapedShell>(n, sigma, floor_fraction, max_dims);
  }
  throw std::invalid_argument("make_sampler: unknown sampler kind");
}

WeightPerturbationConfig WeightPerturbation::thesis_default(const Eigen::VectorXd& initial) {
  WeightPerturbationConfig c;  // the member defaults are the thesis setting (see the header)
  c.initial = initial;
  return c;
}

WeightPerturbation::WeightPerturbation(WeightPerturbationConfig config)
    : config_(std::move(config)), rng_(config_.seed) {
  check_config(config_);
  w_ = config_.initial;
  project(w_);
  const auto n = static_cast<std::size_t>(w_.size());
  sampler_ = make_sampler(config_.sampler, n, config_.sigma, config_.floor_fraction, config_.max_reshape_dims);
  estimate_ = make_estimate(config_);
  // A model prior reshapes from the first draw (docs/design.md §6.5): no isotropic warm-up.
  if (config_.prior_gradient.size() != 0 && reshaping()) sampler_->set_gradient_estimate(config_.prior_gradient);
}

WeightPerturbation::WeightPerturbation(const WeightPerturbation& o)
    : config_(o.config_),
      w_(o.w_),
      rng_(o.rng_),
      sampler_(o.sampler_->clone()),
      estimate_(o.estimate_->clone()),
      baseline_(o.baseline_),
      has_baseline_(o.has_baseline_),
      asks_(o.asks_),
      tells_(o.tells_),
      updates_(o.updates_),
      mirror_due_(o.mirror_due_),
      pair_trial_(o.pair_trial_),
      pair_centre_(o.pair_centre_),
      pair_z_(o.pair_z_),
      partner_told_(o.partner_told_),
      partner_trial_(o.partner_trial_),
      partner_reward_(o.partner_reward_),
      partner_weight_(o.partner_weight_),
      partner_z_(o.partner_z_),
      update_(o.update_),
      scaled_update_(o.scaled_update_),
      direction_(o.direction_),
      previous_(o.previous_),
      blend_(o.blend_),
      feasible_(o.feasible_),
      shortened_(o.shortened_),
      dropped_(o.dropped_),
      capped_(o.capped_) {}

WeightPerturbation& WeightPerturbation::operator=(const WeightPerturbation& o) {
  if (this != &o) *this = WeightPerturbation(o);
  return *this;
}

void WeightPerturbation::project(Eigen::Ref<Eigen::VectorXd> v) const {
  if (config_.lower.size() == v.size()) v = v.cwiseMax(config_.lower);
  if (config_.upper.size() == v.size()) v = v.cwiseMin(config_.upper);
}

Ask WeightPerturbation::ask() {
  const bool antithetic = config_.baseline == BaselineMode::Antithetic;
  if (antithetic && mirror_due_) return ask_mirrored();
  Ask a;
  a.trial = asks_++;
  const bool nominal = config_.baseline == BaselineMode::Episodic && a.trial % 2 == 0;
  a.kind = nominal ? Ask::Kind::Nominal : Ask::Kind::Perturbed;
  a.policy = w_;
  a.z = Eigen::VectorXd::Zero(w_.size());
  if (!nominal) {
    sampler_->sample(rng_, a.z);
    a.policy += a.z;
    project(a.policy);
    a.z = a.policy - w_;  // the perturbation actually run
  }
  if (antithetic) {
    mirror_due_ = true;
    pair_trial_ = a.trial;
    pair_centre_ = w_;
    pair_z_ = a.z;
  }
  return a;
}

Ask WeightPerturbation::ask_mirrored() {
  // About the pair's centre, not the current w: a pipelined tell may have moved w in between,
  // and the difference r₊ − r₋ only cancels the reward at the centre if both sides share it.
  Ask a;
  a.trial = asks_++;
  a.kind = Ask::Kind::Mirrored;
  a.policy = pair_centre_ - pair_z_;
  project(a.policy);
  a.z = a.policy - pair_centre_;
  mirror_due_ = false;
  return a;
}

void WeightPerturbation::withdraw(const Ask& a) {
  if (config_.baseline == BaselineMode::Antithetic && a.kind == Ask::Kind::Perturbed && mirror_due_ &&
      a.trial == pair_trial_)
    mirror_due_ = false;  // its mirror alone could never be paired
}

double WeightPerturbation::tell(const Ask& a, double reward, double weight) {
  if (!std::isfinite(reward))
    throw std::invalid_argument("WeightPerturbation::tell: reward of trial " + std::to_string(a.trial) +
                                " is not finite (" + std::to_string(reward) +
                                "); drop the trial instead of telling it");
  if (!(weight > 0.0 && weight <= 1.0))
    throw std::invalid_argument("WeightPerturbation::tell: weight " + std::to_string(weight) + " of trial " +
                                std::to_string(a.trial) + " is outside (0, 1]");
  if (a.z.size() != w_.size())
    throw std::invalid_argument("WeightPerturbation::tell: Ask has " + std::to_string(a.z.size()) +
                                " components, learner has " + std::to_string(w_.size()));
  const bool antithetic = config_.baseline == BaselineMode::Antithetic;
  if ((a.kind == Ask::Kind::Mirrored && !antithetic) || (a.kind == Ask::Kind::Nominal && antithetic))
    throw std::invalid_argument("WeightPerturbation::tell: trial " + std::to_string(a.trial) + " is a " +
                                (a.kind == Ask::Kind::Nominal ? "nominal" : "mirrored") +
                                " ask, which a learner with the " + to_string(config_.baseline) +
                                " baseline never asks");
  ++tells_;
  if (antithetic) {
    tell_antithetic(a, reward, weight);
    return reward;
  }
  if (weight < 1.0 && has_baseline_) reward = baseline_ + weight * (reward - baseline_);
  if (a.kind == Ask::Kind::Nominal) {
    baseline_ = reward;
    has_baseline_ = true;
    return reward;
  }
  if (!has_baseline_) {
    if (config_.baseline == BaselineMode::Episodic)
      throw std::invalid_argument("WeightPerturbation::tell: episodic mode needs the nominal trial's reward first");
    baseline_ = reward;  // online: the first reward only starts the average
    has_baseline_ = true;
    return reward;
  }
  if (const double unit = step_unit(baseline_); unit > 0.0)
    apply_update(a.z, (reward - baseline_) / unit, reward / unit);
  if (config_.baseline == BaselineMode::Online)
    baseline_ = config_.baseline_decay * baseline_ + (1.0 - config_.baseline_decay) * reward;
  return reward;
}

void WeightPerturbation::tell_antithetic(const Ask& a, double reward, double weight) {
  // The online average is kept for baseline() only; it never enters Δw here.
  baseline_ = has_baseline_ ? config_.baseline_decay * baseline_ + (1.0 - config_.baseline_decay) * reward : reward;
  has_baseline_ = true;
  if (a.kind == Ask::Kind::Perturbed) {
    partner_told_ = true;
    partner_trial_ = a.trial;
    partner_reward_ = reward;
    partner_weight_ = weight;
    partner_z_ = a.z;
    return;
  }
  if (!partner_told_ || partner_trial_ + 1 != a.trial) return;  // its partner was dropped
  partner_told_ = false;
  // The pair's mean reward is its baseline, so it is also the relative step's unit.
  const double unit = step_unit(0.5 * (partner_reward_ + reward));
  if (unit == 0.0) return;
  direction_ = 0.5 * (partner_z_ - a.z);
  // A pair is as trustworthy as its less trusted flap.
  const double half_difference = std::min(partner_weight_, weight) * 0.5 * (partner_reward_ - reward) / unit;
  apply_update(direction_, half_difference, half_difference);
}

double WeightPerturbation::step_unit(double reference) const {
  if (!config_.relative_step) return 1.0;  // eq. 4.1 as written: dividing by 1 leaves every bit as it was
  const double magnitude = std::abs(reference);
  return magnitude >= kMinRelativeBaseline ? magnitude : 0.0;  // too small to divide by: skip (header)
}

void WeightPerturbation::apply_update(const Eigen::VectorXd& z, double advantage, double observed) {
  double factor = config_.learning_rate * advantage;  // |Δw| / |z|, clamped by the step cap
  if (config_.max_step > 0.0 && std::abs(factor) > config_.max_step) {
    factor = std::copysign(config_.max_step, factor);
    ++capped_;
  }
  update_ = factor * z;  // member scratch: no allocation
  previous_ = w_;
  w_ += update_;
  project(w_);
  keep_feasible();
  ++updates_;
  after_update(z, observed, update_);
}

void WeightPerturbation::keep_feasible() {
  if (!feasible_ || feasible_(w_)) return;
  // From outside the set (a start or an old checkpoint's mean) any step is taken: dropping them
  // would hold w outside for ever.
  if (!feasible_(previous_)) return;
  double fraction = 1.0;
  for (int i = 0; i < kMaxFeasibleHalvings; ++i) {
    fraction *= 0.5;
    w_ = previous_ + fraction * update_;
    project(w_);
    if (feasible_(w_)) {
      ++shortened_;
      return;
    }
  }
  w_ = previous_;
  ++dropped_;
}

// `observed` is what the regression estimate fits against z: the reward, or for an antithetic pair
// (r₊ − r₋)/2 along z = d (≈ gᵀd, intercept 0).
void WeightPerturbation::after_update(const Eigen::VectorXd& z, double observed, const Eigen::VectorXd& update) {
  // The estimate sees Σ⁻¹Δw, an unbiased sample of the gradient whatever the sampling shape
  // (E[Δw] = η Σ ∇r). For isotropic sampling this is the thesis' average of updates up to scale;
  // once reshaped, averaging raw Δw would feed the shape back into itself (variance on an axis →
  // updates along it → more variance on it) and collapse the distribution onto one axis.
  // Unreshaped samplers have Σ = σ² I (the shell's Gaussian twin too): skip building Σ per trial.
  if (reshaping())
    scaled_update_ = update.cwiseQuotient(sampler_->sigmas().cwiseAbs2());
  else
    scaled_update_ = update / (config_.sigma * config_.sigma);
  estimate_->observe(z, observed, scaled_update_);
  const std::uint64_t perturbed_tells = config_.baseline == BaselineMode::Episodic ? updates_ : tells_;
  if (config_.prior_gradient.size() != 0 && reshaping())
    reshape_with_prior(perturbed_tells);
  else if (reshaping() && estimate_->ready() && perturbed_tells + 1 >= config_.first_reshaped_trial)
    sampler_->set_gradient_estimate(estimate_->gradient());
}

bool WeightPerturbation::reshaping() const {
  return config_.sampler == SamplerKind::ReshapedGaussian || config_.sampler == SamplerKind::ReshapedShell;
}

double WeightPerturbation::prior_weight(std::uint64_t perturbed_tells) const {
  if (config_.prior_gradient.size() == 0) return 0.0;
  return 1.0 / (1.0 + static_cast<double>(perturbed_tells) / config_.prior_trials);
}

void WeightPerturbation::reshape_with_prior(std::uint64_t perturbed_tells) {
  const double lambda = prior_weight(perturbed_tells);
  // Each side as per-knot shares of its squared norm: the model's gradient and the learner's own
  // estimate differ in scale by orders of magnitude (the model's curvature against a noisy average),
  // and reshaping sees only the shape, so λ is the model's share of it.
  const double prior_norm2 = config_.prior_gradient.squaredNorm();
  blend_ = config_.prior_gradient.cwiseAbs2() * (prior_norm2 > 0.0 ? lambda / prior_norm2 : 0.0);
  if (estimate_->ready()) {
    const Eigen::VectorXd own = estimate_->gradient();
    const double own_norm2 = own.squaredNorm();
    if (own_norm2 > 0.0) blend_ += own.cwiseAbs2() * ((1.0 - lambda) / own_norm2);
  }
  blend_ = blend_.cwiseSqrt();
  sampler_->set_gradient_estimate(blend_);
}

}  // namespace heave::learning
