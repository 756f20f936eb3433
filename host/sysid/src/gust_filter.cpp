// The fit model's gust filter (gust_filter.hpp).
#include "heave/sysid/gust_filter.hpp"

#include <algorithm>
#include <cmath>

#include "heave/common/rig_spec.hpp"

namespace heave::sysid {

GustFilter::GustFilter(const sim::PlantConfig& c, double heaving_mass_kg, double tick_s) {
  sigma_ = c.turbulence_rel;
  if (!(sigma_ > 0.0) || !(c.turbulence_corr_s > 0.0) || !(tick_s > 0.0)) return;
  on_ = true;
  decay_ = std::exp(-tick_s / c.turbulence_corr_s);
  q_ = sigma_ * sigma_ * (1.0 - decay_ * decay_);
  p_ = sigma_ * sigma_;
  // The block mean of the model's z-ddot telescopes into two slopes kBlockTicks apart, each from
  // two encoder readings with uniform quantisation (rms count / sqrt 12); the load cell's noise
  // averages over the block. Their sum is the observation's variance.
  const double quant_m = rig_spec::kLinearEncoderCountM / std::sqrt(12.0);
  const double accel_mps2 = 2.0 * quant_m / (kBlockTicks * tick_s * tick_s);
  r_ = std::pow(heaving_mass_kg * accel_mps2, 2) + c.load_cell_noise_N * c.load_cell_noise_N / kBlockTicks;
}

double GustFilter::update(double residual_N, double slope_N) {
  if (!on_) return 0.0;
  gust_ *= decay_;
  p_ = decay_ * decay_ * p_ + q_;
  if (std::isfinite(residual_N) && std::isfinite(slope_N)) {
    sum_r_ += residual_N;
    sum_h_ += slope_N;
  }
  if (++n_ < kBlockTicks) return gust_;
  const double nu = sum_r_ / n_, h = sum_h_ / n_;  // the innovation and its slope in g
  const double k = p_ * h / (h * h * p_ + r_);
  gust_ = std::clamp(gust_ + k * nu, -kMaxSigmas * sigma_, kMaxSigmas * sigma_);
  p_ -= k * h * p_;
  sum_r_ = sum_h_ = 0.0;
  n_ = 0;
  return gust_;
}

}  // namespace heave::sysid
