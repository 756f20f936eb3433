// The tasks of the learning benchmark (`heave bench learn`, `heave evaluate`, docs/benchmarks.md):
// one noisy flap of a simulated wing, or one sample of a noisy 5-D quadratic bowl, for given
// parameters; the noise-free reward of any parameters (the yardstick the curves are drawn with);
// and the noise-free optimum the targets (90 %, 95 %) are fractions of.
//
// A wing flap is one period of the plant (sim/) with z prescribed exactly, at plant noise level 1
// (turbulence), the plant's state carried from flap to flap as on the rig, so every flap after a
// change of policy carries that change's transient. The firmware's double-buffered policy table
// is left out on purpose: it needs the next policy one period ahead, which a synchronous optimiser
// (NLopt's callbacks, an external CMA-ES) cannot give without spending an extra flap on each
// evaluation; this benchmark compares the optimisers, not the pipeline.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heave/learning/peers/optimizer.hpp"
#include "heave/sim/plant.hpp"
#include "heave/sim/prescribed_run.hpp"

namespace heave::bench {

enum class TaskKind { Rigid, Rubber, Pitching, Bowl };
std::optional<TaskKind> parse_task(const std::string& name);  // rigid, rubber, pitching, bowl
std::string task_name(TaskKind kind);

struct TaskSpec {
  TaskKind kind = TaskKind::Rigid;
  Eigen::VectorXd x0;        // start: the smoothed square's knots, peak-normalised (as the session starts)
  learning::peers::Box box;  // [-1.5, 1.5] per knot (the session's knot_bound)
  double period_s = 1.0, amplitude_m = 0.05;
  // The reward's unit (thesis §3.6: m in 1/(mg·...) is a free scale) differs per wing; a learner whose
  // step is proportional to the reward (WP, SPSA) gets its rate multiplied by this, as `heave demo`
  // does (bench::learning_rate_scale): the rigid wing's reward over this task's, both at the start.
  double reward_scale = 1.0;
};
TaskSpec task_spec(TaskKind kind);

// Noise-free optimum of a task: wings by NLopt LN_BOBYQA on the noise-free plant from several
// starts (bench::best_noise_free), computed once per process; the bowl's is 1 by construction.
double noise_free_optimum(TaskKind kind);

// The noisy 5-D bowl: r(x) = 1 − q(x)/q(x0) + ε, q(x) = (x − x*)ᵀ A (x − x*), A = Qᵀ diag(1..16) Q
// with a fixed random rotation Q and fixed x*, ε ~ N(0, kBowlNoise²): 0 at the start, 1 at the
// optimum; kBowlNoise is the rigid wing's flap-to-flap reward noise relative to its optimum.
constexpr double kBowlNoise = 0.02;

class FlapTask {
 public:
  FlapTask(TaskKind kind, std::uint64_t seed, double noise_level = 1.0);
  ~FlapTask();
  FlapTask(const FlapTask&) = delete;
  FlapTask& operator=(const FlapTask&) = delete;

  const TaskSpec& spec() const { return spec_; }
  // One noisy flap (or bowl sample). Parameters the rig would refuse (a shape outside the rig's
  // speed/acceleration limits, or all zero) give reward 0 and still cost the flap.
  double flap(const Eigen::VectorXd& x);
  double true_reward(const Eigen::VectorXd& x) const;  // noise-free
  long flaps() const { return flaps_; }
  long refused() const { return refused_; }

 private:
  TaskSpec spec_;
  std::unique_ptr<sim::PrescribedRunner> runner_;  // wings only
  std::uint64_t noise_state_;                      // bowl noise (splitmix64 + Box-Muller)
  double noise_level_;
  long flaps_ = 0, refused_ = 0;
};

// COCO-style record of one run: the noise-free reward of the algorithm's current mean policy
// (as a fraction of the optimum) every `every` flaps, and the first flap reaching each target.
class TraceRecorder {
 public:
  TraceRecorder(const FlapTask& task, long every, double optimum);
  // After each flap: `flaps` spent so far and the current mean policy.
  void record(long flaps, const Eigen::VectorXd& mean);
  void finish(long flaps, const Eigen::VectorXd& mean);
  struct Point {
    long flaps;
    double fraction;  // noise-free reward of the mean / optimum
  };
  const std::vector<Point>& points() const { return points_; }

 private:
  void evaluate(long flaps, const Eigen::VectorXd& mean);
  const FlapTask& task_;
  long every_;
  double optimum_;
  std::vector<Point> points_;
  Eigen::VectorXd last_x_;
  double last_fraction_ = 0.0;
};

// First flap count at which the trace reaches `fraction` (-1 = never within the run).
long flaps_to_reach(const std::vector<TraceRecorder::Point>& points, double fraction);

}  // namespace heave::bench
