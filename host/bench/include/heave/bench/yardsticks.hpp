// The offline yardsticks a learning run is measured against: the noise-free steady reward of a
// waveform on the plant with z prescribed, each wing's reward scale, and the best noise-free
// waveform (NLopt). They use the plant alone, never the firmware.
#pragma once

#include "heave/common/waveform.hpp"
#include "heave/sim/plant.hpp"

namespace heave::bench {

// Noise-free steady reward of a waveform on the plant with z prescribed.
double noise_free_reward(sim::Wing wing, const Waveform& w);

// The learning-rate factor that puts a wing's rewards in the rigid wing's units at the start
// waveform. The thesis ran every wing with the same learner (§5.1.1) and treats the reward's m as a
// free scale (§3.6), but the WP step eta (r - b) z is proportional to it: at T = 2 s the pitching
// wing's rewards are 4.5-6x the rigid wing's at 1 s, and the same eta diverges (knots to -1).
double learning_rate_scale(sim::Wing wing, const Waveform::Params& start, double period_s);

// The best noise-free reward over the five shape parameters at T and A, by NLopt LN_BOBYQA from
// several starts (sine, square, triangle). Returns the best parameters and their reward.
struct Optimum {
  Waveform::Params params{};
  double reward = 0.0;
  int evaluations = 0;
};
Optimum best_noise_free(sim::Wing wing, double period_s, double amplitude_m, int max_evals = 300);

}  // namespace heave::bench
