// A waveform run through the firmware's own controller on the simulated plant (`heave simulate`
// without --prescribed): the rig centres the yoke, then runs the waveform, and every flap's record
// is the rig's own trial (the reward from the rig's sensors, as on the real tank).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "heave/common/waveform.hpp"
#include "heave/rig/config.hpp"
#include "heave/sim/plant.hpp"
#include "heave/sim/prescribed_run.hpp"

namespace heave::simrig {

struct ClosedLoopStats {
  std::int64_t ticks = 0;    // control ticks run (centering included)
  double centering_s = 0.0;  // simulated time to READY [s]
};

// The rig refused the waveform (its limits, whole ticks): `heave simulate` exits 3 on it, as
// `heave waveform` does (heave/common/exit_code.hpp).
class PolicyRejected : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Centre, then run warmup + flaps periods of `w`; one record per recorded flap. kick_radps: spin
// given to the wing when the run starts (the symmetric rigid wing needs one; it would have died out
// during centering if given at t = 0). The loop hands the rig the same waveform again at every
// boundary, so that no period repeats late; those re-sends are no change of policy, and the records
// keep POLICY_CHANGED for the first flap only. Throws PolicyRejected when the rig refuses the
// waveform, heave::Error when centering fails or the run stops early.
std::vector<sim::FlapRecord> run_closed_loop(const sim::PlantConfig& plant_cfg, const rig::RigConfig& rig_cfg,
                                             const Waveform& w, int flaps, int warmup_flaps, double kick_radps,
                                             ClosedLoopStats* stats = nullptr);

// A fixed schedule of policies instead of one waveform, as a host would send one trial's policy
// after another but without a learner (heave reproduce's Fig. 5-3): period i (0 = the first warm-up
// period) runs schedule(i), handed to the rig at the boundary before it (seq i + 1; the firmware
// swaps its double buffer there). schedule(i) returning the same object as schedule(i - 1) is a
// re-send, not a change: POLICY_CHANGED is kept only where the object changes. A period the rig ran
// late (POLICY_LATE) ran the previous policy again. All policies must share one period.
using PolicySchedule = std::function<const Waveform&(int period)>;
std::vector<sim::FlapRecord> run_closed_loop(const sim::PlantConfig& plant_cfg, const rig::RigConfig& rig_cfg,
                                             const PolicySchedule& schedule, int flaps, int warmup_flaps,
                                             double kick_radps, ClosedLoopStats* stats = nullptr);

}  // namespace heave::simrig
