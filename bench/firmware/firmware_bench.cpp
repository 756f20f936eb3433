// heave-rig speed: the tick's compute time (goal: median <= 1 µs) and the closed-loop simulated-time
// ratio (plant + devices + firmware in one thread over inproc:, as `heave simulate` runs it).
// The realtime wake-up jitter soak is `heave-rig --jitter-soak SECONDS` (prints p50/p99/max, misses).
#include <time.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>

#include "heave/common/clock.hpp"
#include "heave/simrig/sim_rig.hpp"

namespace {

using heave::simrig::SimRig;
using heave::simrig::SimRigOptions;

using heave::clock::mono_ns;

// A rig centred and running the nominal sine, its host feeding a policy every period.
struct RunningRig {
  SimRig rig{SimRigOptions{}};
  heave::Waveform w = heave::Waveform::from_preset(heave::Preset::Sine, 1.0, 0.03);
  std::int64_t seq = 1;
  RunningRig() {
    if (!rig.center()) throw std::runtime_error("centering failed");
    rig.policy(seq, w);
    rig.command(heave::command_t::START);
    rig.run_ticks(10);
  }
  void feed() {
    if (rig.core().wants_next_policy()) rig.policy(++seq, w);
    rig.drain();
  }
};

// Loop compute per tick: drain the bus into the core, core.tick, send DRIVE_COMMAND + SYNC.
// The plant and devices run between ticks, untimed. Counters: per-tick median and p99 [ns].
void BM_TickCompute(benchmark::State& state) {
  RunningRig r;
  std::vector<std::int64_t> samples;
  samples.reserve(1 << 20);
  for (auto _ : state) {
    const std::int64_t t0 = mono_ns();
    r.rig.loop().tick_and_send();
    const std::int64_t t1 = mono_ns();
    state.SetIterationTime(double(t1 - t0) * 1e-9);
    if (samples.size() < samples.capacity()) samples.push_back(t1 - t0);
    r.rig.devices().poll();
    r.rig.loop().await_answers();
    r.feed();
  }
  std::sort(samples.begin(), samples.end());
  if (!samples.empty()) {
    state.counters["median_ns"] = double(samples[samples.size() / 2]);
    state.counters["p99_ns"] = double(samples[samples.size() * 99 / 100]);
  }
  state.counters["running"] = r.rig.state() == heave::status_t::RUNNING ? 1 : 0;
}
BENCHMARK(BM_TickCompute)->UseManualTime()->Iterations(200000);

// Whole closed loop (plant + devices + loop + core): simulated seconds per wall-clock second.
void BM_ClosedLoopSimulatedTimeRatio(benchmark::State& state) {
  RunningRig r;
  const std::int64_t ticks_per_iter = 1000;  // one second of simulated time
  std::int64_t wall_ns = 0;
  for (auto _ : state) {
    const std::int64_t t0 = mono_ns();
    for (std::int64_t i = 0; i < ticks_per_iter; ++i) {
      r.rig.step_rt();
      r.feed();
    }
    wall_ns += mono_ns() - t0;
  }
  const double sim_s = double(state.iterations()) * double(ticks_per_iter) * 1e-3;
  state.counters["sim_time_ratio"] = sim_s / (double(wall_ns) * 1e-9);
  state.counters["running"] = r.rig.state() == heave::status_t::RUNNING ? 1 : 0;
}
BENCHMARK(BM_ClosedLoopSimulatedTimeRatio)->Unit(benchmark::kMillisecond)->Iterations(30);

}  // namespace

BENCHMARK_MAIN();
