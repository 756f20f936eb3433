#include "heave/rig/reward_calculator.hpp"

#include <cmath>

namespace heave::rig {

RewardCalculator::RewardCalculator(const RewardConfig& cfg, double tick_period_s) noexcept
    : integrator_(cfg.mass_kg, cfg.min_work_J), dt_s_(tick_period_s) {}

void RewardCalculator::begin(std::int64_t run_id, std::int64_t policy_seq, std::int32_t flags) noexcept {
  integrator_.reset();
  active_ = true;
  run_id_ = run_id;
  seq_ = policy_seq;
  flags_ = flags;
  n_ = 0;
  err2_sum_ = 0.0;
  rate_sum_ = 0.0;
}

void RewardCalculator::add(const RewardSample& s) noexcept {
  if (!active_) return;
  integrator_.add(dt_s_, s.xdot_mps, s.force_N, s.zdot_mps);
  ++n_;
  err2_sum_ += s.tracking_error_m * s.tracking_error_m;
  rate_sum_ += s.rate_radps;
  if (s.saturated) flags_ |= int32_t{heave::trial_t::SATURATED};
  if (s.lost) flags_ |= int32_t{heave::trial_t::LOST_SAMPLES};
}

heave::trial_t RewardCalculator::finish() const noexcept {
  heave::trial_t t{};
  const heave::RewardResult r = integrator_.result();
  t.run_id = run_id_;
  t.policy_seq = seq_;
  t.period_s = r.duration_s;
  t.reward = r.reward;
  t.distance_m = r.distance_m;
  t.work_J = r.work_J;
  t.num_samples = n_;
  t.tracking_rms_m = n_ > 0 ? std::sqrt(err2_sum_ / n_) : 0.0;
  t.mean_rate_radps = n_ > 0 ? rate_sum_ / n_ : 0.0;
  std::int32_t flags = flags_;
  if (r.flags & heave::RewardResult::kNoEnergy) flags |= int32_t{heave::trial_t::NO_ENERGY};
  if (r.flags & (heave::RewardResult::kNonFinite | heave::RewardResult::kTooFewSamples))
    flags |= int32_t{heave::trial_t::LOST_SAMPLES};
  t.flags = flags;
  return t;
}

}  // namespace heave::rig
