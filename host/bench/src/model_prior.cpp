#include "heave/bench/model_prior.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <nlopt.hpp>
#include <toml++/toml.h>

#include "heave/bench/yardsticks.hpp"
#include "heave/common/error.hpp"
#include "heave/sim/plant_file.hpp"

namespace heave::bench {
namespace {

constexpr double kInitialStep = 0.1;    // COBYLA's first simplex [knots]: twice σ, a few draws' reach
constexpr double kRelativeXTol = 1e-4;  // as the yardstick's optimum (yardsticks.cpp)
// A limit counts as active at the optimum when within this fraction of it.
constexpr double kActiveLimitFraction = 0.01;

using Vec = Eigen::VectorXd;

Waveform waveform_of(const Vec& w, const session::PolicyConfig& p) {
  return Waveform(Waveform::to_params(std::span<const double>(w.data(), static_cast<std::size_t>(w.size()))),
                  p.period_s, p.amplitude_m);
}

Vec peak_normalised(const Vec& w) {
  const double peak = w.cwiseAbs().maxCoeff();
  return peak > 0.0 ? Vec(w / peak) : w;
}

Vec knots_of(const Waveform::Params& p) {
  Vec w(static_cast<Eigen::Index>(p.size()));
  for (std::size_t i = 0; i < p.size(); ++i) w[static_cast<Eigen::Index>(i)] = p[i];
  return peak_normalised(w);
}

// The model and the problem as the learner sees it; counts evaluations, keeps the best feasible point.
struct Problem {
  const sim::PlantConfig& model;
  const session::LearnConfig& config;
  int evaluations = 0;
  Vec best;
  double best_reward = -1.0;

  double reward(const Vec& w) {
    ++evaluations;
    const Waveform wf = waveform_of(w, config.policy);
    return wf.well_formed() ? noise_free_reward(model, wf) : 0.0;
  }
  bool feasible(const Vec& w) const { return waveform_of(w, config.policy).validate(config.policy.limits).empty(); }
};

double objective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto* p = static_cast<Problem*>(data);
  const Vec w = Eigen::Map<const Vec>(x.data(), static_cast<Eigen::Index>(x.size()));
  const double r = p->reward(w);
  if (r > p->best_reward && p->feasible(w)) {
    p->best_reward = r;
    p->best = w;
  }
  return r;
}

// fc(x) ≤ 0: the peak speed (which = 0) or acceleration (1) at most (1 − margin) of its limit.
struct LimitConstraint {
  const session::PolicyConfig* policy;
  int which;
};
double limit_constraint(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  const auto* c = static_cast<LimitConstraint*>(data);
  const Vec w = Eigen::Map<const Vec>(x.data(), static_cast<Eigen::Index>(x.size()));
  const Waveform wf = waveform_of(w, *c->policy);
  if (!wf.well_formed()) return 1.0;  // the zero shape: outside the set
  const WaveformLimits& l = c->policy->limits;
  const double ratio = c->which == 0 ? wf.peak_speed_mps() / l.max_speed_mps : wf.peak_accel_mps2() / l.max_accel_mps2;
  return ratio - (1.0 - kPriorLimitMargin);
}

void optimise_from(Problem& problem, const Vec& start, int budget) {
  const auto n = static_cast<unsigned>(start.size());
  const double bound = problem.config.learner.knot_bound;
  nlopt::opt opt(nlopt::LN_COBYLA, n);
  opt.set_max_objective(objective, &problem);
  LimitConstraint speed{&problem.config.policy, 0}, accel{&problem.config.policy, 1};
  opt.add_inequality_constraint(limit_constraint, &speed, 0.0);
  opt.add_inequality_constraint(limit_constraint, &accel, 0.0);
  opt.set_lower_bounds(std::vector<double>(n, -bound));
  opt.set_upper_bounds(std::vector<double>(n, bound));
  opt.set_initial_step(kInitialStep);
  opt.set_xtol_rel(kRelativeXTol);
  opt.set_maxeval(budget);
  std::vector<double> x(start.data(), start.data() + start.size());
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    // Stopped on roundoff near a flat optimum: the best feasible point is kept by the objective.
  }
}

// Central differences: ∇r and the full Hessian from 1 + 2N + 4·N(N−1)/2 evaluations.
void differentiate(Problem& problem, ModelPrior& out, double h) {
  const Eigen::Index n = out.optimum.size();
  const int before = problem.evaluations;
  const double r0 = out.reward;
  out.gradient = Vec::Zero(n);
  out.hessian = Eigen::MatrixXd::Zero(n, n);
  auto at = [&](Eigen::Index i, double si, Eigen::Index j, double sj) {
    Vec w = out.optimum;
    w[i] += si * h;
    if (j >= 0) w[j] += sj * h;
    return problem.reward(w);
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    const double plus = at(i, 1, -1, 0), minus = at(i, -1, -1, 0);
    out.gradient[i] = (plus - minus) / (2.0 * h);
    out.hessian(i, i) = (plus - 2.0 * r0 + minus) / (h * h);
  }
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double v = (at(i, 1, j, 1) - at(i, 1, j, -1) - at(i, -1, j, 1) + at(i, -1, j, -1)) / (4.0 * h * h);
      out.hessian(i, j) = out.hessian(j, i) = v;
    }
  out.curvature = (out.hessian * out.hessian).diagonal().cwiseSqrt();
  out.difference_evaluations = problem.evaluations - before;
}

}  // namespace

ModelPrior solve_model_prior(const sim::PlantConfig& model, const session::LearnConfig& config,
                             const PriorOptions& options) {
  if (options.max_evaluations < 20)
    throw ConfigError("prior: an evaluation budget of " + std::to_string(options.max_evaluations) +
                      " is too small (expected at least 20: COBYLA's first simplex is N + 1 = 6 per start)");
  if (!(options.difference_step > 0.0 && options.difference_step < 0.5))
    throw ConfigError("prior: difference step " + std::to_string(options.difference_step) +
                      " knots (expected 0 < step < 0.5)");
  Problem problem{model, config, 0, Vec(), -1.0};
  std::vector<Vec> starts{knots_of(config.policy.start)};
  for (Preset p : {Preset::Sine, Preset::Triangle, Preset::Square}) {
    const Vec w = knots_of(Waveform::preset_params(p));
    if (w != starts.front()) starts.push_back(w);  // the config's start is often the sine
  }
  std::erase_if(starts, [&](const Vec& w) { return !problem.feasible(w); });
  if (starts.empty())
    throw ConfigError("prior: neither the start nor a preset is inside [policy]'s limits at period_s = " +
                      std::to_string(config.policy.period_s) + " s, amplitude_m = " +
                      std::to_string(config.policy.amplitude_m) + " m (widen the limits or lower the amplitude)");
  ModelPrior out;
  out.start_reward = problem.reward(starts.front());
  const int per_start = options.max_evaluations / static_cast<int>(starts.size());
  for (const Vec& s : starts) optimise_from(problem, s, per_start);
  out.optimiser_evaluations = problem.evaluations;
  if (!(problem.best_reward > 0.0))
    throw ConfigError("prior: the model's best reward is " + std::to_string(problem.best_reward) +
                      " (expected > 0: a plant file whose plate never moves forward is no model of a tank)");
  out.optimum = peak_normalised(problem.best);
  out.reward = problem.reward(out.optimum);  // normalising changes no shape, but count its evaluation
  const Waveform wf = waveform_of(out.optimum, config.policy);
  const WaveformLimits& l = config.policy.limits;
  out.on_limit = wf.peak_speed_mps() > (1.0 - kActiveLimitFraction) * l.max_speed_mps ||
                 wf.peak_accel_mps2() > (1.0 - kActiveLimitFraction) * l.max_accel_mps2;
  differentiate(problem, out, options.difference_step);
  return out;
}

void apply_prior(session::LearnConfig& config, const ModelPrior& prior, const std::string& path) {
  for (std::size_t i = 0; i < Waveform::kNumParams; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    config.policy.start[i] = prior.optimum[k];
    config.prior.gradient[i] = prior.gradient[k];
    config.prior.curvature[i] = prior.curvature[k];
  }
  config.policy.start_name = "prior";
  config.prior.path = path;
  config.prior.model_reward = prior.reward;
  config.prior.solved = true;
}

ModelPrior prior_from_file(const std::string& path, session::LearnConfig& config) {
  const sim::PlantConfig model = sim::read_plant_file(path);
  ModelPrior prior;
  try {
    prior = solve_model_prior(model, config);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  apply_prior(config, prior, path);
  return prior;
}

std::string to_toml(const ModelPrior& prior, const std::string& path) {
  auto array = [](const Vec& v) {
    toml::array a;
    for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
    return a;
  };
  toml::array hessian;
  for (Eigen::Index i = 0; i < prior.hessian.rows(); ++i) hessian.push_back(array(prior.hessian.row(i).transpose()));
  const toml::table root{{"model", path},
                         {"optimum", array(prior.optimum)},
                         {"reward", prior.reward},
                         {"start_reward", prior.start_reward},
                         {"gradient", array(prior.gradient)},
                         {"hessian", hessian},
                         {"curvature", array(prior.curvature)},
                         {"on_limit", prior.on_limit},
                         {"optimiser_evaluations", prior.optimiser_evaluations},
                         {"difference_evaluations", prior.difference_evaluations}};
  std::ostringstream os;
  os << "# The model prior (docs/design.md §6.5): the model's noise-free optimum over the learner's knots,\n"
        "# its gradient and Hessian there (central differences). Written by heave learn / heave demo --prior.\n"
     << root << "\n";
  return os.str();
}

}  // namespace heave::bench
