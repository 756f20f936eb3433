// `heave excite` (docs/sysid.md §4): a short, safe excitation run for identification, logged like
// any run. A learning session whose learner does not learn (a vanishing step) and draws wide,
// unreshaped Gaussian perturbations of the start shape: every flap a different waveform, each one
// checked against the rig's WaveformLimits before it is sent (the session draws again when one is
// not); every tick's raw sample kept; after the last flap the rig stops and holds the plate at rest
// while the wing spins down (the bearing and slip-ring friction, the edge drag, the noise at rest).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "heave/session/config.hpp"
#include "heave/sim/plant.hpp"

namespace heave::sysid {

struct ExciteOptions {
  int flaps = 60;
  double sigma = 0.3;         // perturbation size, relative to the start shape's norm
  double spin_down_s = 30.0;  // plate at rest after the last flap (raw samples are kept up to 60 s)
  std::uint64_t seed = 1;
  int priming_flaps = 10;  // the start shape first, while the wing spins up
};

// The session config of an excitation run (a config `heave learn --config` also runs as it is).
session::LearnConfig excite_config(const ExciteOptions& options, sim::Wing wing);

struct ExciteResult {
  bool ok = false;
  std::string outcome;
  std::int64_t flaps = 0;
  double sim_time_s = 0.0;
};

// A logged run's configuration run again against the in-process rig of `plant` (the same
// waveforms, drawn from the config's learner seed), with the plant's turbulence and sensor noise
// from `rig_seed`, and `after_finish_s` of rest after the last flap; writes the run directory `out`.
ExciteResult replay_in_process(const session::LearnConfig& config, const sim::PlantConfig& plant,
                               const std::filesystem::path& out, std::uint64_t rig_seed, double after_finish_s,
                               double noise_level = 1.0);

// The excitation against the in-process rig (plant + emulated devices + RigCore, simrig::SessionRig)
// of `plant` at `noise_level`; writes the run directory `out` (which must not exist).
ExciteResult excite_in_process(const sim::PlantConfig& plant, const std::filesystem::path& out,
                               const ExciteOptions& options, double noise_level = 1.0);

}  // namespace heave::sysid
