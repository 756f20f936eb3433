// What `heave monitor`'s page shows, built from the rig's and the host's messages alone
// (docs/monitor.md §2): every flap's reward with the moving average and best so far, the forward
// speed, the policy that ran against the measured z of the last period, the rig's state, faults and
// rejections, flaps done and remaining. No I/O, no clock, no threads: a feed calls on_*() with the
// time it got each message, and gets back the updates to push to the page (JSON, one per SSE event).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace heave::monitor {

// The defaults, and why: the moving average spans the progress line's 50 trials (heave learn's
// ProgressPrinter); 200 points draw a waveform smoothly at a page's width; signals refresh at 5 Hz,
// which a person can read and which costs nothing at the rig's 20 Hz status or lockstep's faster.
inline constexpr int kAverageWindow = 50;
inline constexpr int kWaveformPoints = 200;
inline constexpr std::int64_t kSignalsPeriodUs = 200'000;
inline constexpr std::size_t kMaxLogLines = 500;  // state changes, faults, rejections kept for late pages

struct MonitorSettings {
  std::int64_t budget_flaps = 0;  // the run's flap budget after priming (stop.max_flaps); 0: unknown
  bool priming = true;            // the run primes after each START ([priming] max_flaps > 0)
  std::string source;             // what is watched, for the page: an LCM URL or a run directory
};

// One update for the page: an SSE event name and its JSON data.
struct Update {
  std::string event;  // snapshot | trial | policy | period | status | log
  std::string json;
};

// Counts for tests and the command's last line.
struct MonitorCounts {
  std::int64_t flaps = 0;          // every trial_t of the run
  std::int64_t priming_flaps = 0;  // of which priming (docs/monitor.md §2)
  std::int64_t learning_flaps = 0;
  std::int64_t missed_flaps = 0;  // trial_index skipped: a HEAVE_TRIAL that never arrived
  std::int64_t periods = 0;       // measured periods completed from HEAVE_RAW
  double last_reward = 0.0;
  double best_reward = 0.0;
  double moving_average = 0.0;
  int state = -1;  // status_t state, -1 before the first status
};

class MonitorState {
 public:
  explicit MonitorState(MonitorSettings settings = {});
  ~MonitorState();
  MonitorState(const MonitorState&) = delete;
  MonitorState& operator=(const MonitorState&) = delete;

  // `at_us`: when the message arrived (wall clock live, the log's timestamp in a replay).
  std::vector<Update> on_trial(const heave::trial_t& m, std::int64_t at_us);
  std::vector<Update> on_status(const heave::status_t& m, std::int64_t at_us);
  std::vector<Update> on_policy(const heave::policy_t& m, std::int64_t at_us);
  std::vector<Update> on_raw(const heave::raw_sample_t& m, std::int64_t at_us);
  // HEAVE_RAW as it comes, live or logged: each of the batch's samples in order, as above.
  std::vector<Update> on_raw(const heave::raw_batch_t& m, std::int64_t at_us);

  // Everything so far as one `snapshot` update, for a page that connects late or falls behind.
  Update snapshot() const;
  MonitorCounts counts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The fault's name from status_t.fault_message ("NAME: summary ..."; docs/faults.md), "" for none.
std::string fault_name(int fault_code, const std::string& fault_message);
// IDLE, CENTERING, ... for status_t's state constants; "?" for anything else.
const char* state_name(int state);

}  // namespace heave::monitor
