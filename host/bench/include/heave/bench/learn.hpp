// The algorithms of `heave bench learn` and one run of one of them on one task (bench_tasks.hpp):
// the project's weight perturbation with its four samplers, SPSA, ARS, PGPE, CMA-ES (Debian's
// python3-cmaes through `heave evaluate`, scripts/cmaes_driver.py) and NLopt's BOBYQA, Sbplx,
// COBYLA, each spending one noisy flap per evaluation, every flap counted.
//
// Hyper-parameters: every algorithm gets the same number of settings (9) in the tuning sweep,
// a 3×3 grid of (step scale s, perturbation scale p) ∈ {0.5, 1, 2}² around its base values, or,
// for NLopt's single knob, 9 initial steps 0.1·2^((i−4)/2); docs/benchmarks.md lists them.
#pragma once

#include <string>
#include <vector>

#include "heave/bench/tasks.hpp"

namespace heave::bench {

enum class Algo {
  WpGaussian,
  WpShell,
  WpReshaped,
  WpReshapedShell,
  WpAntitheticShell,
  WpAntitheticReshapedShell,
  WpCappedReshapedShell,  // heave learn's learner: reshaped shell with its step cap (max_step)
  Spsa,
  Ars,
  Pgpe,
  Cmaes,
  Bobyqa,
  Sbplx,
  Cobyla
};
const std::vector<Algo>& all_algorithms();
std::string algo_name(Algo a);  // wp-gaussian, ..., wp-reshaped-shell, wp-antithetic-shell, spsa, ...
std::optional<Algo> parse_algo(const std::string& name);

struct Hyper {
  int index = 4;        // 0..8 in the sweep grid; 4 = the base setting (s = p = 1)
  double centre = 1.0;  // the grid's centre: s and p are multiplied by it (an extended sweep)
  double step_scale() const;
  double perturb_scale() const;
  std::string label(Algo a) const;  // the concrete values, e.g. "lr=2 sigma=0.05"
};
constexpr int kSweepSize = 9;

struct RunSpec {
  Algo algo = Algo::WpReshapedShell;
  TaskKind task = TaskKind::Rigid;
  std::uint64_t seed = 1;
  long budget = 1000;
  long eval_every = 25;
  Hyper hyper;
  std::string self_exe;      // the heave executable (CMA-ES runs `heave evaluate` through the driver)
  std::string cmaes_driver;  // scripts/cmaes_driver.py
  std::string scratch_dir;   // CMA-ES trace files
};

struct RunResult {
  std::vector<TraceRecorder::Point> trace;
  long flaps = 0;             // flaps spent (== budget for a complete run)
  long refused = 0;           // parameters the rig would refuse (reward 0, flap spent)
  long priming_flaps = 0;     // the start policy's flaps before the first evaluation, not in `flaps`
  bool primed_steady = true;  // false: priming gave up at its limit (FlapTask::primed_steady)
  double wall_s = 0.0;
  std::string error;  // empty on success
};

RunResult run_one(const RunSpec& spec);

}  // namespace heave::bench
