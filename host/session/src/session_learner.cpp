// The learner a session runs (Session::learner_config): the weight-perturbation config from a
// LearnConfig, with a model prior's start, gradient and step cap (docs/design.md §6.5).
#include <algorithm>
#include <cmath>
#include <limits>

#include "heave/session/session.hpp"

namespace heave::session {

double Session::prior_learning_rate_cap(const LearnConfig& c) {
  if (!c.prior.solved) return std::numeric_limits<double>::infinity();
  double h = 0.0;  // the stiffest knot's curvature, |(H e_i)|
  for (double v : c.prior.curvature) h = std::max(h, std::abs(v));
  const double b = std::abs(c.prior.model_reward), sigma2 = c.learner.sigma * c.learner.sigma;
  if (!(h > 0.0) || !(b > 0.0) || !(sigma2 > 0.0)) return std::numeric_limits<double>::infinity();
  // Along that knot the mean contracts by a = eta sigma^2 h (/ b with the relative step) a step, and
  // a draw's curvature loss (1/2) h z^2 is noise in the step: the stationary loss is
  // kappa a / (4 (2 - a)) of b, kappa = sigma^2 h / b. Solved for a at kPriorStationaryLoss:
  const double kappa = sigma2 * h / b, tau = kPriorStationaryLoss;
  const double a = 8.0 * tau / (kappa + 4.0 * tau);
  return c.learner.relative_step ? a / kappa : a / (sigma2 * h);
}

heave::learning::WeightPerturbationConfig Session::learner_config(const LearnConfig& c) {
  // w0: the start shape with its peak knot at 1 (the knots' scale carries no meaning); the box
  // [-knot_bound, knot_bound] keeps the mean's norm bounded so the learning rate cannot drift away.
  Waveform::Params p = c.policy.start;
  double peak = 0.0;
  for (double v : p) peak = std::max(peak, std::abs(v));
  Eigen::VectorXd w0(static_cast<Eigen::Index>(Waveform::kNumParams));
  for (std::size_t i = 0; i < p.size(); ++i) w0[static_cast<Eigen::Index>(i)] = p[i] / peak;
  auto wc = heave::learning::WeightPerturbation::thesis_default(w0);
  wc.sigma = c.learner.sigma;
  wc.learning_rate = c.learner.learning_rate;
  wc.relative_step = c.learner.relative_step;
  wc.max_step = c.learner.max_step;
  wc.baseline_decay = c.learner.baseline_decay;
  wc.baseline = heave::learning::parse_baseline_mode(c.learner.baseline);  // checked by validate()
  wc.seed = c.learner.seed;
  wc.sampler = heave::learning::sampler_kind(c.learner.sampler, c.learner.reshape);  // checked by validate()
  wc.lower = Eigen::VectorXd::Constant(w0.size(), -c.learner.knot_bound);
  wc.upper = Eigen::VectorXd::Constant(w0.size(), c.learner.knot_bound);
  if (c.prior.solved) {
    wc.learning_rate = std::min(wc.learning_rate, prior_learning_rate_cap(c));
    // The model's gradient in the estimate's units, E[Σ⁻¹Δw] = η ∇r/|b| (relative step) or η ∇r
    // (weight_perturbation.hpp, "Model prior"), with the curvature's pull over offset_knots.
    const double unit = wc.learning_rate / (wc.relative_step ? c.prior.model_reward : 1.0);
    wc.prior_gradient.resize(w0.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double g = c.prior.gradient[i], h = c.prior.offset_knots * c.prior.curvature[i];
      wc.prior_gradient[static_cast<Eigen::Index>(i)] = unit * std::sqrt(g * g + h * h);
    }
    wc.prior_trials = c.prior.trust_trials;
  }
  return wc;
}

}  // namespace heave::session
