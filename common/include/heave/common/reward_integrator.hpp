// The reward of thesis eq. 3.3 and docs/design.md §3.2: inverse cost of transport over one period,
//   c = m g ∫ x-dot dt / ∫ |F_z z-dot| dt,
// with x the distance travelled by the wing (angle × effective radius), F_z the load-cell force and
// z-dot the heave velocity. Samples are integrated by the trapezoidal rule; where the power F_z·z-dot
// changes sign between two samples the |.| is integrated exactly for a linear power (two triangles),
// so piecewise-linear signals integrate exactly. add() is noexcept and allocation-free (1 kHz tick).
#pragma once

#include <cstdint>

namespace heave {

struct RewardResult {
  static constexpr std::uint32_t kNoEnergy = 1u;       // work below the floor: reward is 0, not inf/NaN
  static constexpr std::uint32_t kNonFinite = 2u;      // a non-finite sample was seen and ignored
  static constexpr std::uint32_t kTooFewSamples = 4u;  // fewer than two samples: nothing integrated

  double reward = 0.0;      // c [-] (0 when flagged)
  double distance_m = 0.0;  // ∫ x-dot dt [m]
  double work_J = 0.0;      // ∫ |F_z z-dot| dt [J]
  double duration_s = 0.0;  // time integrated [s]
  std::int32_t num_samples = 0;
  std::uint32_t flags = 0;
  bool valid() const noexcept { return flags == 0; }
};

class RewardIntegrator {
 public:
  static constexpr double kGravity_mps2 = 9.80665;
  // mass_kg: the m of eq. 3.3 (a fixed scale of the reward). min_work_J: below this the period had
  // no energy input and the reward is flagged instead of divided by ~0.
  explicit RewardIntegrator(double mass_kg = 1.0, double min_work_J = 1e-9) noexcept;

  void reset() noexcept;
  // One sample, dt_s after the previous one (ignored for the first sample of a period).
  void add(double dt_s, double xdot_mps, double force_N, double zdot_mps) noexcept;
  // The result over the samples since reset(); does not reset.
  RewardResult result() const noexcept;

  double mass_kg() const noexcept { return mass_kg_; }

 private:
  double mass_kg_;
  double min_work_J_;
  double distance_m_ = 0.0;
  double work_J_ = 0.0;
  double duration_s_ = 0.0;
  double prev_xdot_ = 0.0;
  double prev_power_W_ = 0.0;
  std::int32_t n_ = 0;
  bool non_finite_ = false;
};

}  // namespace heave
