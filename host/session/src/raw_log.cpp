// RawLogFilter: the 1 kHz samples a run keeps (docs/design.md §6.3).
#include "heave/session/raw_log.hpp"

#include <algorithm>
#include <cstdio>

#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/session/session.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace heave::session {

bool RawLogFilter::keep_period() const {
  if (periods_since_start_ <= config_.raw_after_start_flaps) return true;
  return config_.raw_every_flaps > 0 && periods_ % config_.raw_every_flaps == 0;
}

bool RawLogFilter::keep(const heave::raw_sample_t& sample) {
  if (!config_.raw) return false;
  const bool running = sample.state == heave::status_t::RUNNING;
  // Outside RUNNING (idle, centering, ready, stopping): the spin-up's lead-in, kept when the first
  // periods after START are; a new START restarts that count.
  if (!running) {
    was_running_ = false;
    periods_since_start_ = 0;
    keeping_ = false;
    // A long stretch outside RUNNING (paused on a fault, say) keeps only its first minute.
    ++ticks_outside_;
    const bool kept = config_.raw_after_start_flaps > 0 && ticks_outside_ <= kMaxTicksOutsideRunning;
    kept_ += kept ? 1 : 0;
    return kept;
  }
  ticks_outside_ = 0;
  bool kept = keeping_;
  if (sample.phase_s == 0.0) {  // a boundary: it closes the kept period (if any) and opens the next
    ++periods_;
    ++periods_since_start_;
    keeping_ = keep_period();
    kept = kept || keeping_;
  } else if (!was_running_) {  // RUNNING without a boundary yet (a sample lost): like the lead-in
    kept = config_.raw_after_start_flaps > 0;
  }
  was_running_ = true;
  kept_ += kept ? 1 : 0;
  return kept;
}

namespace {

constexpr double kTicksPerSecond = 1000.0;   // the rig's control rate (docs/design.md §4)
constexpr double kLogRecordHeader_B = 28.0;  // LCM log event: sync, number, time, two lengths
constexpr double kFlapsCsvRow_B = 130.0;     // measured rows of flaps.csv and trials.csv
constexpr double kTrialsCsvRow_B = 230.0;
constexpr double kBytesMargin = 1.1;  // warn 10 % before the estimate would fill the disk

template <typename Msg>
double record_bytes(const Msg& m, const std::string& channel) {
  return kLogRecordHeader_B + static_cast<double>(channel.size()) + static_cast<double>(m.getEncodedSize());
}

// A kept sample's share of the log: the rig sends full batches of MAX_SAMPLES but for one partial
// batch per drain of its queue (every status period or sooner), and a kept run is logged as the
// batches it came in, so full batches are the figure; the partial ones add about 1 % at 20 Hz.
double raw_sample_bytes(const std::string& channel) {
  heave::raw_batch_t full{};
  full.n = heave::raw_batch_t::MAX_SAMPLES;
  full.samples.resize(static_cast<std::size_t>(full.n));
  return record_bytes(full, channel) / static_cast<double>(full.n);
}

}  // namespace

double expected_log_bytes(const LearnConfig& c, std::int64_t flaps) {
  heave::policy_t policy{};
  policy.num_params = 5;
  policy.params.assign(5, 0.0);
  const double per_flap = record_bytes(heave::trial_t{}, c.link.trial_channel) +
                          record_bytes(policy, c.link.policy_channel) + kFlapsCsvRow_B + kTrialsCsvRow_B;
  double raw_periods = 0.0;
  if (c.log.raw) {
    const double every = c.log.raw_every_flaps > 0 ? 1.0 / c.log.raw_every_flaps : 0.0;
    raw_periods = static_cast<double>(flaps) * every + std::min<double>(c.log.raw_after_start_flaps, flaps);
  }
  const double raw_bytes = raw_periods * c.policy.period_s * kTicksPerSecond * raw_sample_bytes(c.link.raw_channel);
  return per_flap * static_cast<double>(flaps) + raw_bytes;
}

std::optional<std::string> disk_space_warning(const std::filesystem::path& dir, const LearnConfig& config,
                                              std::int64_t flaps) {
  std::error_code ec;
  const auto space = std::filesystem::space(dir, ec);
  if (ec) return "warning: cannot tell the free space under " + dir.string() + ": " + ec.message();
  const double need = kBytesMargin * expected_log_bytes(config, flaps);
  if (static_cast<double>(space.available) >= need) return std::nullopt;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "warning: %lld more flaps need about %.0f MB of logs but %s has %.0f MB free; the run will "
                "stop when the disk is full (free space, fewer flaps, or keep fewer raw samples: [log] "
                "raw_every_flaps)",
                static_cast<long long>(flaps), need / 1e6, dir.string().c_str(),
                static_cast<double>(space.available) / 1e6);
  return std::string(buf);
}

// The session's side: kept samples go to the event log (none without a run directory), one event
// per run of consecutive kept samples of the batch, so an event always holds consecutive ticks.
void Session::on_raw(const heave::raw_batch_t& msg) {
  if (!dir_) return;
  const auto flush = [&] {
    raw_kept_.n = static_cast<std::int16_t>(raw_kept_.samples.size());
    dir_->log_raw(raw_kept_);  // nothing when empty
    raw_kept_.samples.clear();
  };
  raw_kept_.utime = msg.utime;
  raw_kept_.samples.clear();
  const std::size_t count = std::min(msg.samples.size(), static_cast<std::size_t>(std::max<int>(msg.n, 0)));
  for (std::size_t i = 0; i < count; ++i) {
    const std::int64_t tick = msg.samples[i].tick;
    if (raw_last_tick_ >= 0 && tick > raw_last_tick_ + 1) {
      if (raw_lost_ == 0)
        note("raw samples lost in transit: ticks " + std::to_string(raw_last_tick_ + 1) + " to " +
             std::to_string(tick - 1) + " never arrived (later gaps are counted, not noted)");
      raw_lost_ += tick - raw_last_tick_ - 1;
    }
    // A rig that restarted counts from 0 again: a new count, no loss.
    if (tick > raw_last_tick_ || tick + 1 < raw_last_tick_) raw_last_tick_ = tick;
    if (raw_filter_.keep(msg.samples[i]))
      raw_kept_.samples.push_back(msg.samples[i]);
    else
      flush();
  }
  flush();
}

}  // namespace heave::session
