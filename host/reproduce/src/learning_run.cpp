// run_learning (learning_run.hpp): the wiring of `heave demo` (host/app/cmd_demo.cpp) without its
// flags and printing.
#include "learning_run.hpp"

#include "heave/bench/yardsticks.hpp"
#include "heave/common/rig_spec.hpp"
#include "heave/reproduce/figure.hpp"
#include "heave/session/run_directory.hpp"
#include "heave/session/session.hpp"
#include "heave/simrig/session_rig.hpp"

namespace heave::reproduce::detail {

namespace {
constexpr double kSlackFlaps = 200.0;  // simulated time beyond 2 periods a flap (as heave demo)
}

LearningRun run_learning(sim::Wing wing, Preset start, int flaps, std::uint64_t seed,
                         const std::filesystem::path& dir) {
  session::LearnConfig cfg;
  cfg.run_id = static_cast<std::int64_t>(seed);
  cfg.policy.period_s = wing == sim::Wing::Pitching ? rig_spec::kPitchingPeriod_s : rig_spec::kNominalPeriod_s;
  cfg.policy.amplitude_m = rig_spec::kNominalAmplitude_m;
  cfg.policy.start = Waveform::preset_params(start);
  cfg.policy.start_name = std::string(preset_name(start));
  cfg.learner.seed = seed;
  cfg.stop.max_flaps = flaps;
  std::filesystem::remove_all(dir);
  auto run_dir = session::RunDirectory::create(dir, cfg);
  run_dir->set_durable(false);
  run_dir->note("plant: wing " + std::string(sim::wing_name(wing)) + ", shipped plant; heave reproduce");
  simrig::SessionRigOptions ro;
  ro.wing = wing;
  ro.seed = seed;
  ro.raw = false;
  simrig::SessionRig rig(ro);
  session::Session s(cfg, run_dir.get(), rig);
  const bool in_time = rig.run(s, cfg.policy.period_s * (2.0 * flaps + cfg.priming.max_flaps + kSlackFlaps));
  if (!in_time || s.phase() != session::Session::Phase::Done)
    throw ReproduceError("learning run " + dir.string() + " did not finish in its simulated time");
  run_dir->mark_finished({s.outcome(), s.progress().flaps});
  LearningRun out;
  out.period_s = cfg.policy.period_s;
  const sim::PlantConfig plant = sim::PlantConfig::for_wing(wing);
  const Waveform w0(cfg.policy.start, cfg.policy.period_s, cfg.policy.amplitude_m);
  const Waveform wf = s.mean_waveform();
  out.start_reward = bench::noise_free_reward(plant, w0);
  out.final_reward = bench::noise_free_reward(plant, wf);
  out.final_params = wf.normalized_params();
  run_dir.reset();
  out.curve = session::read_run(dir);
  return out;
}

}  // namespace heave::reproduce::detail
