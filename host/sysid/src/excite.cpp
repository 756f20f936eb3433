// The excitation run (excite.hpp, docs/sysid.md §4).
#include "heave/sysid/excite.hpp"

#include "heave/common/rig_spec.hpp"
#include "heave/common/waveform.hpp"
#include "heave/session/run_directory.hpp"
#include "heave/session/session.hpp"
#include "heave/simrig/session_rig.hpp"

namespace heave::sysid {
namespace {

// The learner must stay at the start shape (every flap a fresh perturbation of it, none a step
// towards better ones), but the config requires a positive rate: this one moves the mean by less
// than 1e-6 of its norm over a whole excitation.
constexpr double kNoLearningRate = 1e-9;
constexpr int kRawKeepAll = 1;

}  // namespace

session::LearnConfig excite_config(const ExciteOptions& o, sim::Wing wing) {
  session::LearnConfig c;
  c.run_id = static_cast<std::int64_t>(o.seed);
  c.policy.period_s = wing == sim::Wing::Pitching ? rig_spec::kPitchingPeriod_s : rig_spec::kNominalPeriod_s;
  c.policy.amplitude_m = rig_spec::kNominalAmplitude_m;
  c.policy.start = Waveform::preset_params(Preset::Sine);
  c.policy.start_name = "sine";
  c.learner.sampler = "gaussian";
  c.learner.reshape = false;
  c.learner.sigma = o.sigma;
  c.learner.learning_rate = kNoLearningRate;
  c.learner.seed = o.seed;
  c.priming.max_flaps = o.priming_flaps;
  c.stop.max_flaps = o.flaps;
  c.log.raw = true;
  c.log.raw_every_flaps = kRawKeepAll;
  c.log.raw_after_start_flaps = o.flaps + o.priming_flaps;
  return c;
}

ExciteResult replay_in_process(const session::LearnConfig& cfg, const sim::PlantConfig& plant,
                               const std::filesystem::path& out, std::uint64_t rig_seed, double after_finish_s,
                               double noise_level) {
  auto dir = session::RunDirectory::create(out, cfg);
  dir->set_durable(false);
  dir->note(std::string("plant: wing ") + std::string(sim::wing_name(plant.wing)) + "; the rig is in-process, no LCM");
  simrig::SessionRigOptions ro;
  ro.wing = plant.wing;
  ro.plant = plant;
  ro.seed = rig_seed;
  ro.noise_level = noise_level;
  ro.after_finish_s = after_finish_s;
  simrig::SessionRig rig(ro);
  session::Session s(cfg, dir.get(), rig, nullptr);
  const std::int64_t flaps = cfg.stop.max_flaps + cfg.priming.max_flaps;
  const bool in_time = rig.run(s, cfg.policy.period_s * (3.0 * static_cast<double>(flaps) + 200.0));
  ExciteResult r;
  r.ok = in_time && s.phase() == session::Session::Phase::Done;
  r.outcome = in_time ? s.outcome() : "the run did not finish in its simulated time";
  r.flaps = s.progress().flaps;
  r.sim_time_s = rig.sim_time_s();
  if (r.ok) dir->mark_finished({r.outcome, r.flaps});
  return r;
}

ExciteResult excite_in_process(const sim::PlantConfig& plant, const std::filesystem::path& out, const ExciteOptions& o,
                               double noise_level) {
  return replay_in_process(excite_config(o, plant.wing), plant, out, o.seed, o.spin_down_s, noise_level);
}

}  // namespace heave::sysid
