// heave_e2e_probe check-raw (e2e_probe.cpp): a run directory's 1 kHz raw samples, read as heave
// sysid reads them (RunDirectory::read_raw): every HEAVE_RAW event decodes, every sample's tick
// follows the one before (none lost on the way), they span at least min_seconds of the rig's
// clock, and the last rest_seconds of it are the rig at rest (not RUNNING: an excitation's
// spin-down). Seconds are the samples' own rig time: late ticks skip periods, so counting ticks
// would understate it.
#pragma once

#include <stdexcept>
#include <string>

namespace heave::e2e {

// A check of heave_e2e_probe that does not hold: main prints it and exits 1.
struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CheckRawOptions {
  std::string run_dir;
  double min_seconds = 0.0;   // of rig time the samples must span [s]
  double rest_seconds = 0.0;  // after the last RUNNING tick [s]
};

// Prints what it found when the check holds; Failure naming what was wrong when not.
void check_raw(const CheckRawOptions& options);

}  // namespace heave::e2e
