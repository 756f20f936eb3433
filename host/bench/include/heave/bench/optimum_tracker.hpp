// How far a session's learner is from a plant's noise-free optimum, flap by flap (`heave demo
// --prior`, its tests and the prior benchmark, docs/benchmarks.md "Learning from the model"): the
// mean's noise-free reward on the true plant at the start (flap 0) and after every trial, and the
// first budget flap at which it reached a fraction of the optimum. Every other observer call is
// passed on to `next`.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "heave/session/session.hpp"
#include "heave/sim/plant.hpp"

namespace heave::bench {

inline constexpr double kTargetFraction = 0.95;  // the benchmark's 95 % (docs/benchmarks.md)

class OptimumTracker final : public session::SessionObserver {
 public:
  struct Point {
    std::int64_t flaps;  // budget flaps when the mean was evaluated (0: the start)
    double fraction;     // its noise-free reward on the true plant / the optimum
  };
  // `optimum_reward` > 0: the true plant's noise-free optimum (solve_model_prior on it).
  OptimumTracker(const sim::PlantConfig& truth, const session::PolicyConfig& policy, double optimum_reward,
                 session::SessionObserver* next = nullptr, double fraction = kTargetFraction);
  // The session to read the mean from; evaluates the start (its mean before any trial).
  void attach(const session::Session& session);

  void on_progress(const session::Progress& p) override;
  void on_note(const std::string& text) override;
  void on_trial(std::int64_t trial, double reward) override;

  // Budget flaps until the mean first reached the fraction (0 when the start did); none if never.
  std::optional<std::int64_t> flaps_to_target() const { return reached_; }
  const std::vector<Point>& points() const { return points_; }

 private:
  void evaluate(std::int64_t flaps);
  const sim::PlantConfig truth_;
  session::PolicyConfig policy_;
  double optimum_;
  double fraction_;
  session::SessionObserver* next_;
  const session::Session* session_ = nullptr;
  std::vector<Point> points_;
  std::optional<std::int64_t> reached_;
};

}  // namespace heave::bench
