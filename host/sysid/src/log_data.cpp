// Reading the runs a fit uses (log_data.hpp). The event log's framing (LCM's: sync word, event
// number, timestamp, channel length, data length, channel, data; big-endian) is walked here by
// hand, because lcm::LogFile stops quietly at a cut event and the fit must not run on half a log.
#include "heave/sysid/log_data.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "heave/common/rig_spec.hpp"
#include "heave/session/run_directory.hpp"
#include "heave/status_t.hpp"

namespace heave::sysid {
namespace {

namespace fs = std::filesystem;
constexpr std::uint32_t kLcmSync = 0xEDA1DA01u;
constexpr int kHeaderBytes = 4 + 8 + 8 + 4 + 4;
constexpr std::int64_t kSettleTicks = 100;
constexpr double kMaxStep_m = 0.002;  // per tick: 2 m/s, four times what the drive reaches
constexpr std::int8_t kCentering = heave::status_t::CENTERING, kFault = heave::status_t::FAULT,
                      kEstop = heave::status_t::ESTOP;

std::uint64_t big_endian(const unsigned char* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

// Tick b came on time after tick a (log_data.hpp).
bool on_time(const heave::raw_sample_t& a, const heave::raw_sample_t& b) {
  constexpr auto kTick_us = static_cast<std::int64_t>(rig_spec::kTick_s * 1e6 + 0.5);
  return std::abs(b.utime - a.utime - kTick_us) <= kMaxTickSlip_us;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

void check_event_log(const fs::path& log_path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(log_path, ec);
  if (ec) throw DataError(log_path.string() + ": cannot read the event log (" + ec.message() + ")");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(log_path.c_str(), "rb"));
  if (!f) throw DataError(log_path.string() + ": cannot open the event log");
  std::uintmax_t at = 0;
  std::int64_t events = 0;
  std::array<unsigned char, kHeaderBytes> h{};
  while (at < size) {
    const auto cut = [&](const std::string& what) {
      throw DataError(log_path.string() + ": the event log is cut: event " + std::to_string(events + 1) + " at byte " +
                      std::to_string(at) + " " + what + " (the file has " + std::to_string(size) +
                      " bytes); a complete log is needed (copy the run again, or fit the runs before it)");
    };
    if (size - at < kHeaderBytes) cut("has no complete header");
    if (std::fseek(f.get(), static_cast<long>(at), SEEK_SET) != 0 ||
        std::fread(h.data(), 1, h.size(), f.get()) != h.size())
      cut("cannot be read");
    if (big_endian(h.data(), 4) != kLcmSync)
      cut("does not begin with LCM's sync word: not an LCM event log, or damaged");
    const std::uint64_t channel = big_endian(h.data() + 20, 4), data = big_endian(h.data() + 24, 4);
    const std::uintmax_t end = at + kHeaderBytes + channel + data;
    if (end > size) cut("ends at byte " + std::to_string(end));
    at = end;
    ++events;
  }
}

LogData load_runs(const std::vector<fs::path>& run_dirs, const LoadOptions& options) {
  if (run_dirs.empty()) throw DataError("no run directory given (expected one or more RUN_DIR)");
  LogData out;
  const std::int64_t min_ticks = static_cast<std::int64_t>(kMinSegment_s / rig_spec::kTick_s);
  for (const fs::path& dir : run_dirs) {
    const fs::path log = dir / session::RunDirectory::kLogFile;
    if (!fs::is_regular_file(log))
      throw DataError(log.string() + ": no event log (expected a run directory of heave learn, demo or excite)");
    check_event_log(log);
    long malformed = 0;
    std::vector<heave::raw_sample_t> raw = session::RunDirectory::read_raw(log, "HEAVE_RAW", &malformed);
    if (malformed > 0)
      throw DataError(log.string() + ": " + std::to_string(malformed) +
                      " HEAVE_RAW events do not decode as raw_batch_t (a damaged log)");
    if (raw.empty())
      throw DataError(log.string() +
                      ": no raw samples (HEAVE_RAW): a fit needs the rig's 1 kHz samples; run the rig with "
                      "--raw and keep them (learn.toml [log] raw = true), or record a run with `heave excite`");
    for (const auto& e : session::RunDirectory::read_log(log))
      if (e.kind == session::LoggedEvent::Kind::Trial) ++out.trials;
    // z is measured from the centre only once centring has found it: samples before the first
    // centring ends, and those of any later centring, are no data (docs/sysid.md §2).
    // The tick that ends centring still reads z from the old zero, so the centre is trusted
    // kSettleTicks after it; a jump in z no drive could make breaks a segment too.
    std::vector<bool> usable(raw.size(), false);
    std::int64_t centred_at = -1;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const bool centring = raw[i].state == kCentering;
      if (!centring && i > 0 && raw[i - 1].state == kCentering) centred_at = raw[i].tick;
      if (raw[i].state == kFault || raw[i].state == kEstop) centred_at = -1;  // a fault may lose the centre
      const bool jump = i > 0 && std::abs(raw[i].z_m - raw[i - 1].z_m) > kMaxStep_m;
      usable[i] = centred_at >= 0 && !centring && !jump && raw[i].tick >= centred_at + kSettleTicks;
    }
    std::size_t begin = 0;
    while (begin < raw.size() && !usable[begin]) ++begin;
    for (std::size_t i = begin + 1; i <= raw.size(); ++i) {
      if (i < raw.size() && usable[i] && raw[i].tick == raw[i - 1].tick + 1) {
        const bool late = !on_time(raw[i - 1], raw[i]);
        out.off_time_ticks += late ? 1 : 0;
        if (!late || options.simulated_plant) continue;
      }
      const auto n = static_cast<std::int64_t>(i - begin);
      if (n >= min_ticks) {
        out.segments.push_back(
            {log, {raw.begin() + static_cast<std::ptrdiff_t>(begin), raw.begin() + static_cast<std::ptrdiff_t>(i)}});
        out.samples += n;
      } else {
        out.dropped_samples += n;
      }
      begin = i;
      while (begin < raw.size() && !usable[begin]) ++begin;
      i = begin;
    }
  }
  if (out.segments.empty())
    throw DataError("no stretch of at least " + std::to_string(static_cast<int>(kMinSegment_s)) +
                    " s of consecutive raw samples in " + run_dirs.front().string() +
                    (run_dirs.size() > 1 ? " and the others" : "") +
                    (out.off_time_ticks > 0 && !options.simulated_plant
                         ? " (" + std::to_string(out.off_time_ticks) +
                               " ticks the rig ran late split them: run it on a PREEMPT_RT kernel, or, if the runs "
                               "drove heave-sim, fit with --simulated-plant)"
                         : std::string()) +
                    ": keep every period's samples (learn.toml [log] raw_every_flaps = 1) or use `heave excite`");
  return out;
}

}  // namespace heave::sysid
