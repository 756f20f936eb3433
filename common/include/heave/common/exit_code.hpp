// The exit codes of all three programs (heave, heave-rig, heave-sim): one table, the README's
// "Exit codes" and docs/design.md §8.1. A code means the same thing whichever program returns it.
#pragma once

namespace heave::exit_code {

constexpr int kSuccess = 0;
constexpr int kFailure = 1;        // the work failed: I/O, LCM, a run that failed, a fault that stopped it
constexpr int kUsage = 2;          // bad input refused before anything moved: a flag, config, key, plant file, run dir
constexpr int kPolicyInvalid = 3;  // the policy breaks the rig's limits (the host's check or the rig's rejection)
constexpr int kTimeout = 4;        // the rig did not answer in time (rig-status), or its safe stop did not end in time

}  // namespace heave::exit_code
