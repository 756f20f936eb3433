// The data a fit reads (docs/sysid.md §2): the 1 kHz raw samples (HEAVE_RAW, raw_batch_t) and the
// trials of one or more run directories, the samples split into stretches of consecutive ticks on
// time: the model integrates one tick (1 ms) a sample, so a tick the rig ran late (its rig time
// more than kMaxTickSlip_us off the tick before's + 1 ms) ends a stretch — in a tank, whose water
// moves in wall-clock time. heave-sim steps its plant one tick per SYNC however late the SYNC is,
// so runs against it are read with LoadOptions::simulated_plant, and a late tick splits nothing.
// A run whose event log is cut (an event runs past the end of the file), holds no raw sample, or
// holds raw events that do not decode is refused with a DataError naming the file and the fault.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "heave/common/error.hpp"
#include "heave/raw_sample_t.hpp"

namespace heave::sysid {

class DataError : public heave::Error {
 public:
  using heave::Error::Error;
};

// A stretch of consecutive ticks of one run.
struct Segment {
  std::filesystem::path source;  // the event log
  std::vector<heave::raw_sample_t> samples;
};

struct LogData {
  std::vector<Segment> segments;     // at least kMinSegment_s long each
  std::int64_t samples = 0;          // in the segments
  std::int64_t dropped_samples = 0;  // in stretches too short to fit
  std::int64_t off_time_ticks = 0;   // ticks whose rig time was off by more than kMaxTickSlip_us
  std::int64_t trials = 0;           // flaps the runs logged
};

inline constexpr double kMinSegment_s = 5.0;  // shorter stretches carry too little after the warm-up
// A tick's rig time may differ from the tick before's + 1 ms by this much (wake-up jitter); a late
// tick (a missed deadline: the rig skips the period, docs/design.md §4.4) differs by whole periods.
inline constexpr std::int64_t kMaxTickSlip_us = 500;

// Checks that every event of an LCM event log lies inside the file (its header and both lengths);
// DataError naming the file, the event's number and byte offset when one runs past the end.
void check_event_log(const std::filesystem::path& log_path);

struct LoadOptions {
  bool simulated_plant = false;  // the runs drove heave-sim: a late tick lost no plant time
};

LogData load_runs(const std::vector<std::filesystem::path>& run_dirs, const LoadOptions& options = {});

}  // namespace heave::sysid
