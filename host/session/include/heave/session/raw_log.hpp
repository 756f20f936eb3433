// Which of the rig's 1 kHz HEAVE_RAW samples a run keeps (docs/design.md §6.3): every Nth period,
// and the first periods after each START together with the ticks outside RUNNING around them
// (centering, spin-down; the first minute of each such stretch), which is what system
// identification needs most and a day's log can afford.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "heave/raw_sample_t.hpp"
#include "heave/session/config.hpp"

namespace heave::session {

class RawLogFilter {
 public:
  static constexpr std::int64_t kMaxTicksOutsideRunning = 60000;  // 60 s: centering takes at most that

  explicit RawLogFilter(const LogConfig& config) : config_(config) {}

  // True when `sample` is to be logged. Samples must come in tick order; a period starts at the
  // tick whose phase_s is 0 (the boundary tick closes one period and opens the next, and is kept
  // when either is).
  bool keep(const heave::raw_sample_t& sample);

  std::int64_t periods() const { return periods_; }  // boundaries seen since the first sample
  std::int64_t kept() const { return kept_; }        // samples kept

 private:
  bool keep_period() const;  // the period that began at the last boundary

  LogConfig config_;
  std::int64_t periods_ = 0;              // boundaries seen
  std::int64_t periods_since_start_ = 0;  // boundaries since the rig last left RUNNING
  bool keeping_ = false;                  // the current period is kept
  bool was_running_ = false;
  std::int64_t ticks_outside_ = 0;  // consecutive samples outside RUNNING
  std::int64_t kept_ = 0;
};

// Bytes a run directory grows by over `flaps` flaps of `config` (event log with the raw samples
// kept, both CSVs), from the messages' encoded sizes; docs/design.md §6.3 gives the figures.
double expected_log_bytes(const LearnConfig& config, std::int64_t flaps);

// A warning when the file system holding `dir` has less free space than `flaps` more flaps would
// need (with a margin of 10 %), naming both figures and what to change; nothing when it fits.
std::optional<std::string> disk_space_warning(const std::filesystem::path& dir, const LearnConfig& config,
                                              std::int64_t flaps);

}  // namespace heave::session
