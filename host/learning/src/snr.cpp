#include "heave/learning/snr.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace heave::learning::snr {
namespace {

void require_dim(std::size_t n, const char* what) {
  if (n < 2) throw std::invalid_argument(std::string(what) + ": N = " + std::to_string(n) + " but the SNR needs N ≥ 2");
}

void require_pair(const Eigen::VectorXd& sigmas, const Eigen::VectorXd& gradient, const char* what) {
  if (sigmas.size() != gradient.size())
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(sigmas.size()) + " sigmas but " +
                                std::to_string(gradient.size()) + " gradient components (need one each)");
  require_dim(static_cast<std::size_t>(sigmas.size()), what);
  if (!sigmas.allFinite() || !gradient.allFinite() || sigmas.minCoeff() < 0.0)
    throw std::invalid_argument(std::string(what) + ": sigmas must be finite and ≥ 0 and the gradient finite");
  if (gradient.squaredNorm() == 0.0)
    throw std::invalid_argument(std::string(what) + ": the gradient is zero (no direction)");
}

}  // namespace

double gaussian(std::size_t n) {
  require_dim(n, "snr::gaussian");
  return 3.0 / static_cast<double>(n - 1);
}

double gaussian_noisy(std::size_t n, double phi) {
  require_dim(n, "snr::gaussian_noisy");
  if (!(phi >= 0.0)) throw std::invalid_argument("snr::gaussian_noisy: phi = " + std::to_string(phi) + " must be ≥ 0");
  if (std::isinf(phi)) return random_walk(n);
  return (phi + 3.0) / (static_cast<double>(n - 1) * (phi + 1.0));
}

double random_walk(std::size_t n) {
  require_dim(n, "snr::random_walk");
  return 1.0 / static_cast<double>(n - 1);
}

double appendix_a24(std::size_t n, double baseline_error, double noise_sd, double sigma, double gradient_norm) {
  if (!(sigma > 0.0) || !(gradient_norm > 0.0))
    throw std::invalid_argument("snr::appendix_a24: sigma and the gradient norm must be > 0");
  const double chi =
      (baseline_error * baseline_error + noise_sd * noise_sd) / (sigma * sigma * gradient_norm * gradient_norm);
  return gaussian_noisy(n, chi);
}

double anisotropic_noisy(const Eigen::VectorXd& sigmas, const Eigen::VectorXd& gradient, double psi) {
  require_pair(sigmas, gradient, "snr::anisotropic");
  if (!(psi >= 0.0)) throw std::invalid_argument("snr::anisotropic_noisy: psi must be ≥ 0");
  // Normalise both (the closed form is scale-free in g; ψ scales with ‖g‖² σ², handled below).
  const double gscale = gradient.cwiseAbs().maxCoeff();
  const Eigen::ArrayXd a = (gradient / gscale).array().square();
  const Eigen::ArrayXd v = sigmas.array().square();
  const double g_total = a.sum(), s1 = (a * v).sum(), s2 = (a * v * v).sum(), vt = v.sum();
  const double psi_n = psi / (gscale * gscale);
  const double signal = 3.0 * s1 * s1 + psi_n * s1;
  const double noise = g_total * (2.0 * s2 + s1 * vt + psi_n * vt) - signal;
  if (noise <= 0.0) return std::numeric_limits<double>::infinity();
  return signal / noise;
}

double anisotropic(const Eigen::VectorXd& sigmas, const Eigen::VectorXd& gradient) {
  return anisotropic_noisy(sigmas, gradient, 0.0);
}

MonteCarloResult monte_carlo(const Cost& cost, const Eigen::VectorXd& w, const Eigen::VectorXd& gradient,
                             const Sampler& sampler, const MonteCarloOptions& o) {
  const auto n = static_cast<Eigen::Index>(sampler.dim());
  if (w.size() != n || gradient.size() != n)
    throw std::invalid_argument("snr::monte_carlo: w has " + std::to_string(w.size()) + " and the gradient " +
                                std::to_string(gradient.size()) + " components but the sampler draws " +
                                std::to_string(n));
  if (!(gradient.squaredNorm() > 0.0)) throw std::invalid_argument("snr::monte_carlo: the true gradient is zero");
  if (o.samples < 2) throw std::invalid_argument("snr::monte_carlo: need at least 2 samples");
  if (!(o.noise_sd >= 0.0)) throw std::invalid_argument("snr::monte_carlo: noise_sd must be ≥ 0");
  const Eigen::VectorXd u = gradient.normalized();
  const double b = o.baseline_is_cost ? cost(w) : o.baseline;
  Rng rng(o.seed);
  Rng noise_rng(o.seed ^ 0x9e3779b97f4a7c15ULL);  // own stream: noise on/off leaves z unchanged
  Eigen::VectorXd z(n), probe(n);
  // Running sums for the ratio and its delta-method standard error.
  double ss = 0.0, sn = 0.0, sss = 0.0, snn = 0.0, ssn = 0.0;
  for (std::size_t m = 0; m < o.samples; ++m) {
    sampler.sample(rng, z);
    probe = w + z;
    const double v = o.noise_sd > 0.0 ? o.noise_sd * noise_rng.normal() : 0.0;
    const double f = cost(probe) + v - b;  // Δw = −f z
    const double par = f * u.dot(z);
    const double sig = par * par;
    const double noi = f * f * z.squaredNorm() - sig;
    ss += sig;
    sn += noi;
    sss += sig * sig;
    snn += noi * noi;
    ssn += sig * noi;
  }
  const double m = static_cast<double>(o.samples);
  MonteCarloResult r;
  r.samples = o.samples;
  r.signal_power = ss / m;
  r.noise_power = sn / m;
  r.snr = r.noise_power > 0.0 ? r.signal_power / r.noise_power : std::numeric_limits<double>::infinity();
  const double var_s = sss / m - r.signal_power * r.signal_power;
  const double var_n = snn / m - r.noise_power * r.noise_power;
  const double cov = ssn / m - r.signal_power * r.noise_power;
  const double rel2 = var_s / (r.signal_power * r.signal_power) + var_n / (r.noise_power * r.noise_power) -
                      2.0 * cov / (r.signal_power * r.noise_power);
  r.standard_error = std::abs(r.snr) * std::sqrt(std::max(rel2, 0.0) / m);
  return r;
}

}  // namespace heave::learning::snr
