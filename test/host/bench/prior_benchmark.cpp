// The learning-from-the-model benchmark (docs/benchmarks.md "Learning from the model"); run by hand,
// one perturbed plant per process (set_task_plant holds for the process):
//   build/ci/test/host/bench/prior_benchmark PLANT_SEED SEEDS BUDGET
// The "true" plant is the rigid plant with every parameter heave sysid fits, and the load cell's
// noise, times (1 ± u), u uniform in [0.2, 0.5], the sign random too: test/host/sysid/recovery_test.cpp's
// recipe and seeds. On it every peer of the harness (bench::run_one, base settings, from the thesis'
// start) and the learner with a prior (Session::learner_config of a config with the prior applied,
// as heave learn --prior runs it) spend BUDGET noisy flaps each; the flaps to 95 % of the plant's own
// optimum are read from the same TraceRecorder every EVERY flaps. Two models: the true plant itself
// (a perfect fit; add the fit's excitation flaps) and the shipped rigid.toml (no fit at all).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "heave/bench/learn.hpp"
#include "heave/bench/model_prior.hpp"
#include "heave/session/session.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/sysid/model.hpp"

namespace {

using namespace heave;
constexpr double kMinPerturbation = 0.2, kMaxPerturbation = 0.5;  // recovery_test.cpp's
constexpr long kEvery = 5;

sim::PlantConfig perturbed(std::uint64_t seed) {
  sim::PlantConfig c = sim::shipped_plant(sim::Wing::Rigid);
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(kMinPerturbation, kMaxPerturbation);
  std::bernoulli_distribution up(0.5);
  for (const sysid::ParamInfo& p : sysid::param_table())
    sysid::set(c, p.id, sysid::get(c, p.id) * (up(g) ? 1.0 + u(g) : 1.0 - u(g)));
  c.load_cell_noise_N *= up(g) ? 1.0 + u(g) : 1.0 - u(g);
  return c;
}

// The learner as heave learn --prior builds it, on the harness's task (one noisy flap per trial).
long prior_run(const sim::PlantConfig& model, std::uint64_t seed, long budget, double optimum, double* start_fraction) {
  session::LearnConfig cfg;
  const bench::TaskSpec spec = bench::task_spec(bench::TaskKind::Rigid);
  for (std::size_t i = 0; i < Waveform::kNumParams; ++i) cfg.policy.start[i] = spec.x0[static_cast<Eigen::Index>(i)];
  bench::apply_prior(cfg, bench::solve_model_prior(model, cfg), "model");
  auto wc = session::Session::learner_config(cfg);
  wc.seed = seed;
  learning::WeightPerturbation wp(wc);
  wp.set_feasible([&](const Eigen::VectorXd& w) {
    return Waveform(Waveform::to_params(std::span<const double>(w.data(), 5)), cfg.policy.period_s,
                    cfg.policy.amplitude_m)
        .validate(cfg.policy.limits)
        .empty();
  });
  bench::FlapTask task(bench::TaskKind::Rigid, seed);
  bench::TraceRecorder trace(task, kEvery, optimum);
  trace.record(0, wp.mean());
  *start_fraction = trace.points().front().fraction;
  for (long f = 1; f <= budget; ++f) {
    const learning::Ask a = wp.ask();
    wp.tell(a, task.flap(a.policy));
    trace.record(f, wp.mean());
  }
  trace.finish(budget, wp.mean());
  return bench::flaps_to_reach(trace.points(), 0.95);
}

double median(std::vector<long> v, long budget) {
  for (long& x : v)
    if (x < 0) x = budget + 1;  // never: above every run that got there
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? double(v[v.size() / 2]) : 0.5 * double(v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void report(const std::string& name, const std::vector<long>& to95, long budget) {
  const long reached = std::count_if(to95.begin(), to95.end(), [](long x) { return x >= 0; });
  std::string runs;
  for (long x : to95) runs += (runs.empty() ? "" : " ") + (x < 0 ? std::string("-") : std::to_string(x));
  const double m = median(to95, budget);
  std::printf("| %s | %s | %ld/%zu | %s |\n", name.c_str(), m > double(budget) ? "never" : std::to_string(m).c_str(),
              reached, to95.size(), runs.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: prior_benchmark PLANT_SEED SEEDS BUDGET\n");
    return 2;
  }
  const std::uint64_t plant_seed = std::strtoull(argv[1], nullptr, 10);
  const int seeds = std::atoi(argv[2]);
  const long budget = std::atol(argv[3]);
  const sim::PlantConfig truth = perturbed(plant_seed);
  bench::set_task_plant(truth);
  const double optimum = bench::noise_free_optimum(bench::TaskKind::Rigid);
  std::printf(
      "plant seed %llu: optimum %.4f (bench::best_noise_free)\n\n| algorithm | median flaps to 95 %% | reached | runs "
      "|\n|---|---|---|---|\n",
      static_cast<unsigned long long>(plant_seed), optimum);
  for (bench::Algo a : bench::all_algorithms()) {
    if (a == bench::Algo::Cmaes) continue;  // needs python3-cmaes through heave evaluate: not here
    std::vector<long> to95;
    for (int s = 1; s <= seeds; ++s) {
      bench::RunSpec spec;
      spec.algo = a;
      spec.seed = static_cast<std::uint64_t>(s);
      spec.budget = budget;
      spec.eval_every = kEvery;
      const bench::RunResult r = bench::run_one(spec);
      to95.push_back(r.error.empty() ? bench::flaps_to_reach(r.trace, 0.95) : -1);
    }
    report(bench::algo_name(a), to95, budget);
  }
  for (const auto& [name, model] : {std::pair<std::string, sim::PlantConfig>{"prior: the true plant", truth},
                                    {"prior: shipped rigid.toml", sim::shipped_plant(sim::Wing::Rigid)}}) {
    std::vector<long> to95;
    double start = 0.0;
    for (int s = 1; s <= seeds; ++s)
      to95.push_back(prior_run(model, static_cast<std::uint64_t>(s), budget, optimum, &start));
    report(name + " (start " + std::to_string(start).substr(0, 5) + ")", to95, budget);
  }
  return 0;
}
