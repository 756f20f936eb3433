#include "heave/learning/reshaped_gaussian.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace heave::learning {

ReshapedGaussian::ReshapedGaussian(std::size_t n, double sigma, double floor_fraction, std::size_t max_dims) {
  if (n == 0) throw std::invalid_argument("ReshapedGaussian: dimension must be ≥ 1");
  if (!(sigma > 0.0) || !std::isfinite(sigma))
    throw std::invalid_argument("ReshapedGaussian: sigma = " + std::to_string(sigma) + " must be finite and > 0");
  if (!(floor_fraction >= 0.0 && floor_fraction <= 1.0))
    throw std::invalid_argument("ReshapedGaussian: floor fraction = " + std::to_string(floor_fraction) +
                                " must be in [0, 1] (a fraction of the isotropic share C/N)");
  options_.total_variance = static_cast<double>(n) * sigma * sigma;
  options_.floor_variance = floor_fraction * sigma * sigma;
  options_.max_dims = max_dims;
  variances_ = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), sigma * sigma);
  last_.variances = variances_;
}

void ReshapedGaussian::sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const {
  for (Eigen::Index i = 0; i < variances_.size(); ++i) z[i] = std::sqrt(variances_[i]) * rng.normal();
}

void ReshapedGaussian::set_gradient_estimate(const Eigen::VectorXd& gradient) {
  if (gradient.size() != variances_.size())
    throw std::invalid_argument("ReshapedGaussian: gradient estimate has " + std::to_string(gradient.size()) +
                                " components, expected " + std::to_string(variances_.size()));
  if (!gradient.allFinite()) return;  // keep the last good shape rather than poison it
  last_ = reshape_variances(gradient, options_);
  variances_ = last_.variances;
}

std::string ReshapedGaussian::save_state() const {
  std::ostringstream os;
  os << variances_.size();
  for (Eigen::Index i = 0; i < variances_.size(); ++i) os << ' ' << hex_double(variances_[i]);
  return os.str();
}

void ReshapedGaussian::restore_state(const std::string& text) {
  std::istringstream is(text);
  Eigen::Index n = 0;
  if (!(is >> n) || n != variances_.size())
    throw std::invalid_argument("ReshapedGaussian::restore_state: expected " + std::to_string(variances_.size()) +
                                " variances, text says '" + text.substr(0, 32) + "'");
  for (Eigen::Index i = 0; i < n; ++i) {
    std::string tok;
    is >> tok;
    variances_[i] = parse_hex_double(tok, "ReshapedGaussian variance " + std::to_string(i));
  }
  last_.variances = variances_;
}

}  // namespace heave::learning
