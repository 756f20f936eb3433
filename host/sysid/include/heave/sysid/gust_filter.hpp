// The turbulence as a process in the fit's model (docs/sysid.md §1): a scalar Kalman filter of the
// relative gust g that scales the plant's pressure loads (Plant::impose_gust), an Ornstein-Uhlenbeck
// process of the plant file's rms and correlation time (`turbulence`), observed through the
// load-cell force. The model predicts each force with the gust estimated from earlier samples only,
// so its residuals are prediction errors, and its wing meets the gusts the real wing met.
#pragma once

#include "heave/sim/plant.hpp"

namespace heave::sysid {

class GustFilter {
 public:
  static constexpr int kBlockTicks = 10;     // residuals averaged over 10 ms per update
  static constexpr double kMaxSigmas = 5.0;  // |g| bound: an OU process passes 5 sigma once in ~10^6 correlation times
  // Off (update() returns 0) when the plant has no turbulence. heaving_mass_kg: plate + added mass,
  // whose z-ddot quantisation is the force residual's noise.
  GustFilter(const sim::PlantConfig& plant, double heaving_mass_kg, double tick_s);

  bool on() const { return on_; }
  // One tick: the force residual (measured minus predicted) [N] and d(force)/dg [N]; the gust for
  // the next step.
  double update(double residual_N, double slope_N);
  double variance() const { return p_; }              // of the estimate, relative gust squared
  double observation_variance() const { return r_; }  // of a block's mean residual [N^2]

 private:
  bool on_ = false;
  double sigma_ = 0.0;  // the gust's stationary rms
  double decay_ = 1.0, q_ = 0.0, r_ = 1.0, p_ = 0.0;
  double gust_ = 0.0, sum_r_ = 0.0, sum_h_ = 0.0;
  int n_ = 0;
};

}  // namespace heave::sysid
