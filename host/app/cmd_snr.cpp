// heave snr closed | mc: the SNR of a weight-perturbation update (thesis §4.2) in closed form,
// or estimated by Monte Carlo on a quadratic bowl.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "heave/learning/gaussian_sampler.hpp"
#include "heave/learning/reshape.hpp"
#include "heave/learning/shell_sampler.hpp"
#include "heave/learning/snr.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

namespace snr = learning::snr;

struct ClosedOptions {
  std::size_t n = 0;
  std::optional<double> phi;
  std::string sigma, grad;
  bool json = false;
};

struct McOptions {
  std::string sampler = "gaussian";
  std::string cost = "quadratic";
  std::size_t n = 0;
  double sigma = 0.01;
  std::optional<double> radius;
  std::string diag;
  double noise = 0.0;
  std::size_t samples = 200000;
  std::uint64_t seed = 1;
  bool json = false;
};

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void run_closed(const ClosedOptions& o) {
  std::optional<Eigen::VectorXd> sig, grad;
  if (!o.sigma.empty()) sig = to_vector(parse_list(o.sigma, "--sigma"));
  if (!o.grad.empty()) grad = to_vector(parse_list(o.grad, "--grad"));
  if (sig.has_value() != grad.has_value()) throw UsageError("--sigma and --grad go together (eq. 4.16 needs both)");
  std::size_t n = o.n;
  if (sig) {
    if (sig->size() != grad->size())
      throw UsageError("--sigma has " + std::to_string(sig->size()) + " values but --grad has " +
                       std::to_string(grad->size()) + " (need one each)");
    if (n != 0 && n != static_cast<std::size_t>(sig->size()))
      throw UsageError("--n " + std::to_string(n) + " disagrees with the " + std::to_string(sig->size()) +
                       " values of --sigma");
    n = static_cast<std::size_t>(sig->size());
    if ((sig->array() < 0.0).any()) throw UsageError("--sigma: every value must be >= 0");
    if (grad->squaredNorm() == 0.0) throw UsageError("--grad: the gradient is zero (no direction to project on)");
  }
  if (n < 2) throw UsageError("--n: the SNR needs N >= 2 parameters (give --n or --sigma/--grad)");
  if (o.phi && !(*o.phi >= 0.0)) throw UsageError("--phi: must be >= 0");
  const double g411 = snr::gaussian(n), rw = snr::random_walk(n);
  const std::optional<double> g414 = o.phi ? std::optional<double>(snr::gaussian_noisy(n, *o.phi)) : std::nullopt;
  const std::optional<double> g416 = sig ? std::optional<double>(snr::anisotropic(*sig, *grad)) : std::nullopt;
  if (o.json) {
    std::printf("{\"n\": %zu, \"eq_4_11\": %.17g, \"eq_4_15\": %.17g", n, g411, rw);
    if (g414) std::printf(", \"phi\": %.17g, \"eq_4_14\": %.17g", *o.phi, *g414);
    if (g416) std::printf(", \"eq_4_16\": %.17g", *g416);
    std::printf("}\n");
    return;
  }
  std::printf("N                       %zu\n", n);
  std::printf("gaussian (eq. 4.11)     %.6g\n", g411);
  if (g414) std::printf("noisy, phi=%-8.4g (eq. 4.14 = A.24)  %.6g\n", *o.phi, *g414);
  std::printf("random walk (eq. 4.15)  %.6g\n", rw);
  if (g416) std::printf("anisotropic (eq. 4.16)  %.6g\n", *g416);
}

std::unique_ptr<learning::Sampler> make_mc_sampler(const McOptions& o, const Eigen::VectorXd& grad) {
  if (o.radius && o.sampler != "shell") throw UsageError("--radius applies only to --sampler shell");
  if (o.sampler == "gaussian") return std::make_unique<learning::GaussianSampler>(o.n, o.sigma);
  if (o.sampler == "shell") {
    if (o.radius) {
      if (!(*o.radius > 0.0)) throw UsageError("--radius: must be > 0");
      return std::make_unique<learning::ShellSampler>(learning::ShellSampler::with_radius(o.n, *o.radius));
    }
    return std::make_unique<learning::ShellSampler>(o.n, o.sigma);
  }
  if (o.sampler == "reshaped") {
    learning::ReshapeOptions r;
    r.total_variance = static_cast<double>(o.n) * o.sigma * o.sigma;
    r.floor_variance = 0.05 * o.sigma * o.sigma;  // the learner's default floor
    return std::make_unique<learning::GaussianSampler>(learning::reshape_variances(grad, r).variances.cwiseSqrt());
  }
  throw UsageError("--sampler: '" + o.sampler + "' is not one of gaussian, shell, reshaped");
}

void run_mc(const McOptions& o) {
  if (o.cost != "quadratic") throw UsageError("--cost: '" + o.cost + "' is not supported (expected quadratic)");
  if (o.n < 2) throw UsageError("--n: the SNR needs N >= 2 parameters");
  if (!(o.sigma > 0.0)) throw UsageError("--sigma: must be > 0");
  if (!(o.noise >= 0.0)) throw UsageError("--noise: the noise sd must be >= 0");
  if (o.samples < 2) throw UsageError("--samples: need at least 2");
  const auto n = static_cast<Eigen::Index>(o.n);
  Eigen::VectorXd diag = Eigen::VectorXd::Ones(n);
  if (!o.diag.empty()) {
    diag = to_vector(parse_list(o.diag, "--diag"));
    if (diag.size() != n)
      throw UsageError("--diag: got " + std::to_string(diag.size()) + " values, expected --n = " + std::to_string(o.n));
    if ((diag.array() <= 0.0).any()) throw UsageError("--diag: the bowl's curvatures must be > 0");
  }
  // J(w) = wᵀ diag(a) w, evaluated at w = 1 where the gradient is 2a.
  const auto cost = [diag](const Eigen::VectorXd& w) { return w.dot(diag.cwiseProduct(w)); };
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(n), grad = 2.0 * diag;
  const auto sampler = make_mc_sampler(o, grad);
  snr::MonteCarloOptions mo;
  mo.samples = o.samples;
  mo.seed = o.seed;
  mo.noise_sd = o.noise;
  const auto r = snr::monte_carlo(cost, w, grad, *sampler, mo);
  // The linearised closed form for the sampler's Gaussian (exact for gaussian/reshaped at small σ).
  const double closed = snr::anisotropic_noisy(sampler->sigmas(), grad, o.noise * o.noise);
  if (o.json) {
    std::printf(
        "{\"sampler\": \"%s\", \"n\": %zu, \"samples\": %zu, \"snr\": %.17g, \"standard_error\": %.17g, "
        "\"signal_power\": %.17g, \"noise_power\": %.17g, \"closed_form\": %.17g}\n",
        o.sampler.c_str(), o.n, r.samples, r.snr, r.standard_error, r.signal_power, r.noise_power, closed);
    return;
  }
  std::printf(
      "sampler        %s\nN              %zu\nsamples        %zu\nsnr            %.6g +- %.2g (1 SE)\n"
      "closed form    %.6g   (linearised %s, eqs. 4.16 + A.24)\n",
      o.sampler.c_str(), o.n, r.samples, r.snr, r.standard_error, closed,
      o.sampler == "shell" ? "Gaussian twin of the shell, E|z| = radius" : "Gaussian");
}

}  // namespace

void add_snr_command(CLI::App& app, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("snr", "Signal-to-noise ratio of a weight-perturbation update (thesis §4.2)");
  cmd->require_subcommand(1);
  auto co = std::make_shared<ClosedOptions>();
  CLI::App* closed = cmd->add_subcommand("closed", "closed forms: eqs. 4.11, 4.14 (= A.24), 4.15, 4.16");
  closed->add_option("--n", co->n, "number of parameters N");
  closed->add_option("--phi", co->phi, "error component phi of eq. 4.14 (>= 0)");
  closed->add_option("--sigma", co->sigma, "per-axis sigma_1,..,sigma_N for eq. 4.16");
  closed->add_option("--grad", co->grad, "true gradient g_1,..,g_N for eq. 4.16");
  closed->add_flag("--json", co->json, "machine-readable output");
  closed->callback([co, &exit_code] {
    run_closed(*co);
    exit_code = 0;
  });
  auto mo = std::make_shared<McOptions>();
  CLI::App* mc = cmd->add_subcommand("mc", "Monte Carlo estimate of eqs. 4.4/4.5 on J = w'diag(a)w at w = 1");
  mc->add_option("--sampler", mo->sampler,
                 "gaussian | shell | reshaped (eq. 4.16 at the true gradient, floor 5 % of sigma^2)")
      ->capture_default_str();
  mc->add_option("--cost", mo->cost, "quadratic")->capture_default_str();
  mc->add_option("--n", mo->n, "number of parameters N (>= 2)")->required();
  mc->add_option("--sigma", mo->sigma, "sigma of the (matching) isotropic Gaussian")->capture_default_str();
  mc->add_option("--radius", mo->radius, "shell radius (default: E|z| of the Gaussian)");
  mc->add_option("--diag", mo->diag, "bowl curvatures a_1,..,a_N (default all 1)");
  mc->add_option("--noise", mo->noise, "sd of additive noise on each cost evaluation")->capture_default_str();
  mc->add_option("--samples", mo->samples, "Monte Carlo samples")->capture_default_str();
  add_seed_option(mc, mo->seed, "random seed");
  mc->add_flag("--json", mo->json, "machine-readable output");
  mc->callback([mo, &exit_code] {
    run_mc(*mo);
    exit_code = 0;
  });
}

}  // namespace heave::cli
