// One simulated learning run as `heave demo` makes it (simrig::SessionRig: plant, emulated CAN
// devices, firmware core in lockstep, the session's learner with its defaults), written to a run
// directory and read back with session::read_run, as `heave plot` reads it. Figs. 5-1 and 5-2.
#pragma once

#include <filesystem>
#include <string>

#include "heave/common/waveform.hpp"
#include "heave/session/plot.hpp"
#include "heave/sim/plant.hpp"

namespace heave::reproduce::detail {

struct LearningRun {
  session::RunCurve curve;
  double start_reward = 0.0, final_reward = 0.0;  // noise-free, z prescribed, steady state
  Waveform::Params final_params{};                // the learner's final mean, peak-normalised
  double period_s = 1.0;
};

// Throws ReproduceError when the run did not finish in its simulated time.
LearningRun run_learning(sim::Wing wing, Preset start, int flaps, std::uint64_t seed, const std::filesystem::path& dir);

}  // namespace heave::reproduce::detail
