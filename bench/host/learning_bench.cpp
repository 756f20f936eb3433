// Speed of the learning library: one reshape solve (eq. 4.16 by SLSQP) and one ask + tell.
#include <benchmark/benchmark.h>

#include "heave/learning/random.hpp"
#include "heave/learning/reshape.hpp"
#include "heave/learning/weight_perturbation.hpp"

namespace {

using namespace heave::learning;

void BM_ReshapeSolve(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(state.range(0));
  Rng rng(3);
  Eigen::VectorXd g(n);
  for (Eigen::Index i = 0; i < n; ++i) g[i] = rng.normal();
  ReshapeOptions o;
  o.total_variance = 0.01 * static_cast<double>(n);
  o.floor_variance = 0.05 * 0.01;
  o.max_dims = 20;
  int evaluations = 0;
  for (auto _ : state) {
    const auto r = reshape_variances(g, o);
    evaluations = r.evaluations;
    benchmark::DoNotOptimize(r.snr_after);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_ReshapeSolve)->Arg(5)->Arg(20)->Arg(100)->Unit(benchmark::kMicrosecond);

// One trial's learner overhead at the thesis setting (N = 5): arg 0 the sampler, arg 1 the
// gradient estimate (0 momentum, 1 Ceres regression); the reshaping samplers re-solve every trial.
void BM_AskTell(benchmark::State& state) {
  auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::Ones(5));
  c.sampler = static_cast<SamplerKind>(state.range(0));
  c.estimate = state.range(1) == 0 ? EstimateKind::Momentum : EstimateKind::Regression;
  WeightPerturbation wp(c);
  double r = 0.0;
  for (auto _ : state) {
    const Ask a = wp.ask();
    r = -a.policy.squaredNorm();
    wp.tell(a, r);
  }
  benchmark::DoNotOptimize(r);
  state.SetLabel(to_string(c.sampler) + (state.range(1) == 0 ? "/momentum" : "/regression"));
}
BENCHMARK(BM_AskTell)
    ->Args({static_cast<int>(SamplerKind::Gaussian), 0})
    ->Args({static_cast<int>(SamplerKind::Shell), 0})
    ->Args({static_cast<int>(SamplerKind::ReshapedShell), 0})
    ->Args({static_cast<int>(SamplerKind::ReshapedShell), 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
