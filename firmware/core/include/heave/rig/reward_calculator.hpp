// RewardCalculator (thesis §3.6, docs/design.md §3.2): heave::RewardIntegrator over each period, fed with
// exactly the samples the loop used (x-dot from the rotary encoder, z-dot from the linear encoder,
// tared F_z), plus tracking RMS and flags; finish() yields the period's heave::trial_t.
#pragma once

#include <cstdint>

#include "heave/common/reward_integrator.hpp"
#include "heave/rig/config.hpp"
#include "heave/trial_t.hpp"

namespace heave::rig {

struct RewardSample {
  double xdot_mps = 0.0;
  double force_N = 0.0;
  double zdot_mps = 0.0;
  double rate_radps = 0.0;
  double tracking_error_m = 0.0;  // z_ref - z
  bool saturated = false;
  bool lost = false;  // some device did not answer this tick's SYNC
};

class RewardCalculator {
 public:
  RewardCalculator(const RewardConfig& cfg, double tick_period_s) noexcept;
  // Start a period: flags are the boundary's POLICY_CHANGED / POLICY_LATE / TRANSIENT.
  void begin(std::int64_t run_id, std::int64_t policy_seq, std::int32_t flags) noexcept;
  void add(const RewardSample& s) noexcept;
  // The period's trial (utime and trial_index filled by the caller). Does not reset.
  heave::trial_t finish() const noexcept;
  bool active() const noexcept { return active_; }
  void stop() noexcept { active_ = false; }
  std::int32_t num_samples() const noexcept { return n_; }

 private:
  heave::RewardIntegrator integrator_;
  double dt_s_;
  bool active_ = false;
  std::int64_t run_id_ = -1;
  std::int64_t seq_ = -1;
  std::int32_t flags_ = 0;
  std::int32_t n_ = 0;
  double err2_sum_ = 0.0;
  double rate_sum_ = 0.0;
};

}  // namespace heave::rig
