// Plant step cost, and simulated seconds per wall second at the 1 kHz tick (the "x real time"
// counter: simulated seconds per wall second; goal 10,000x, floor 2,000x, docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include "heave/sim/prescribed_run.hpp"

using namespace heave::sim;
namespace rig_spec = heave::rig_spec;

namespace {

PlantConfig config_for(int wing_index) {
  const Wing wing = wing_index == 0 ? Wing::Rigid : (wing_index == 1 ? Wing::Rubber : Wing::Pitching);
  return PlantConfig::for_wing(wing);
}

// One prescribed 1 ms step (waveform evaluation included), per wing, and the reward's three signals read.
void BM_PlantStepPrescribed(benchmark::State& state) {
  Plant plant(config_for(int(state.range(0))));
  plant.kick(0.5);
  const auto w = heave::Waveform::from_preset(heave::Preset::Triangle, 1.0, rig_spec::kNominalAmplitude_m);
  double t = 0.0;
  for (auto _ : state) {
    t += rig_spec::kTick_s;
    if (t >= 1.0) t -= 1.0;
    plant.step_prescribed(w.at(t), rig_spec::kTick_s);
    benchmark::DoNotOptimize(plant.reward_signals().forward_speed_mps);
  }
  state.counters["x_real_time"] =
      benchmark::Counter(double(state.iterations()) * rig_spec::kTick_s, benchmark::Counter::kIsRate);
  state.SetLabel(std::string(wing_name(plant.config().wing)));
}
BENCHMARK(BM_PlantStepPrescribed)->Arg(0)->Arg(1)->Arg(2);

// One closed-loop 1 ms step under a PD law (the drive train's 4 substeps), rigid wing.
void BM_PlantStepTorque(benchmark::State& state) {
  Plant plant(config_for(0));
  const auto w = heave::Waveform::from_preset(heave::Preset::Sine, 1.0, rig_spec::kNominalAmplitude_m);
  double t = 0.0;
  for (auto _ : state) {
    t += rig_spec::kTick_s;
    if (t >= 1.0) t -= 1.0;
    const auto ref = w.at(t);
    const Truth s = plant.truth();
    plant.step_torque(180.0 * (ref.z_m - s.z_m) + 5.0 * (ref.zdot_mps - s.zdot_mps), rig_spec::kTick_s);
    benchmark::DoNotOptimize(s.z_m);
  }
  state.counters["x_real_time"] =
      benchmark::Counter(double(state.iterations()) * rig_spec::kTick_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStepTorque);

// A whole 1000-flap prescribed rigid run with per-flap rewards (the goal: 0.1 s).
void BM_ThousandFlapRigidRun(benchmark::State& state) {
  const auto w = heave::Waveform::from_preset(heave::Preset::Sine, 1.0, rig_spec::kNominalAmplitude_m);
  const PlantConfig c = config_for(0);
  for (auto _ : state) {
    auto recs = run_prescribed(c, w, {1000, 0, 0.5});
    benchmark::DoNotOptimize(recs.data());
  }
  state.counters["x_real_time"] = benchmark::Counter(double(state.iterations()) * 1000.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ThousandFlapRigidRun)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
