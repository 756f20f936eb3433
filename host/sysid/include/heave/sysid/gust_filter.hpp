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
  static constexpr double kMinFactor = 0.1;  // 1 + g stays above it: a load never reverses
  // The true model's block-mean force residual on a noise-free log beyond the encoder's
  // quantisation (the timing of z-ddot within a tick, docs/sysid.md §1): calibrated on the shipped
  // rigid plant's noise-free 12-flap excitation, 0.110 N rms of which quantisation is 0.054 N
  // (sysid_model_test checks the sum against that log).
  static constexpr double kModelFloor_N = 0.096;
  // Off (update() returns 0) when the plant has no turbulence. heaving_mass_kg: plate + added mass,
  // whose z-ddot quantisation is the force residual's noise.
  GustFilter(const sim::PlantConfig& plant, double heaving_mass_kg, double tick_s);
  GustFilter() = default;  // off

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
  int n_ = 0, finite_ = 0;  // ticks in the block, and those with finite input
};

}  // namespace heave::sysid
