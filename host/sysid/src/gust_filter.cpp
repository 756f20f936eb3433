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
  // The model's z-ddot is the mean of two neighbouring second differences (model.cpp), so its
  // block mean telescopes into two two-tick slopes kBlockTicks apart: (z[b+1] - z[b-1] - z[a] +
  // z[a-2]) / (2 N dt^2), four readings with uniform quantisation (rms count / sqrt 12), rms
  // quant / (N dt^2). The load cell's noise averages over the block, and the model's own error
  // floor (GustFilter::kModelFloor_N) adds. Their sum is the observation's variance. (Neighbouring
  // blocks share readings and the floor is slow, so the noise is not white: the filter treats it
  // as if it were.)
  const double quant_m = rig_spec::kLinearEncoderCountM / std::sqrt(12.0);
  const double accel_mps2 = quant_m / (kBlockTicks * tick_s * tick_s);
  r_ = std::pow(heaving_mass_kg * accel_mps2, 2) + c.load_cell_noise_N * c.load_cell_noise_N / kBlockTicks +
       kModelFloor_N * kModelFloor_N;
}

double GustFilter::update(double residual_N, double slope_N) {
  if (!on_) return 0.0;
  gust_ *= decay_;
  p_ = decay_ * decay_ * p_ + q_;
  if (std::isfinite(residual_N) && std::isfinite(slope_N)) {
    sum_r_ += residual_N;
    sum_h_ += slope_N;
    ++finite_;
  }
  if (++n_ < kBlockTicks) return gust_;
  if (finite_ > 0) {
    const double nu = sum_r_ / finite_, h = sum_h_ / finite_;  // the innovation and its slope in g
    const double r = r_ * kBlockTicks / finite_;               // fewer samples, a noisier mean
    const double k = p_ * h / (h * h * p_ + r);
    gust_ = std::clamp(gust_ + k * nu, std::max(-kMaxSigmas * sigma_, kMinFactor - 1.0), kMaxSigmas * sigma_);
    p_ -= k * h * p_;
  }
  sum_r_ = sum_h_ = 0.0;
  n_ = finite_ = 0;
  return gust_;
}

}  // namespace heave::sysid
