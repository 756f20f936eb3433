#include "heave/bench/optimum_tracker.hpp"

#include <stdexcept>

#include "heave/bench/yardsticks.hpp"

namespace heave::bench {

OptimumTracker::OptimumTracker(const sim::PlantConfig& truth, const session::PolicyConfig& policy,
                               double optimum_reward, session::SessionObserver* next, double fraction)
    : truth_(truth), policy_(policy), optimum_(optimum_reward), fraction_(fraction), next_(next) {
  if (!(optimum_reward > 0.0))
    throw std::invalid_argument("OptimumTracker: the optimum's reward must be > 0 (a fraction of it is the target)");
}

void OptimumTracker::attach(const session::Session& session) {
  session_ = &session;
  evaluate(0);
}

void OptimumTracker::on_progress(const session::Progress& p) {
  if (next_) next_->on_progress(p);
}

void OptimumTracker::on_note(const std::string& text) {
  if (next_) next_->on_note(text);
}

void OptimumTracker::on_trial(std::int64_t trial, double reward) {
  // progress().flaps already counts the flap that ended the trial (Session::on_trial).
  if (session_) evaluate(session_->progress().flaps);
  if (next_) next_->on_trial(trial, reward);
}

void OptimumTracker::evaluate(std::int64_t flaps) {
  const double r = noise_free_reward(truth_, session_->mean_waveform());
  points_.push_back({flaps, r / optimum_});
  if (!reached_ && r >= fraction_ * optimum_) reached_ = flaps;
}

}  // namespace heave::bench
