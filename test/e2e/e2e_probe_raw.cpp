// heave_e2e_probe check-raw (e2e_probe_raw.hpp).
#include "e2e_probe_raw.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "heave/raw_sample_t.hpp"
#include "heave/session/run_directory.hpp"
#include "heave/status_t.hpp"

namespace heave::e2e {
namespace {

constexpr double kUs = 1e-6;  // s per us

std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

}  // namespace

void check_raw(const CheckRawOptions& o) {
  const std::filesystem::path log = std::filesystem::path(o.run_dir) / session::RunDirectory::kLogFile;
  long malformed = 0;
  const std::vector<raw_sample_t> s = session::RunDirectory::read_raw(log, "HEAVE_RAW", &malformed);
  if (malformed > 0) throw Failure(log.string() + ": " + std::to_string(malformed) + " HEAVE_RAW events do not decode");
  if (s.empty()) throw Failure(log.string() + ": no raw samples");
  long gaps = 0;
  std::size_t first_gap = 0;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i].tick != s[i - 1].tick + 1 && gaps++ == 0) first_gap = i;
  if (gaps > 0)
    throw Failure(std::to_string(gaps) + " gaps in the ticks, the first from " + std::to_string(s[first_gap - 1].tick) +
                  " to " + std::to_string(s[first_gap].tick));
  const double seconds = kUs * static_cast<double>(s.back().utime - s.front().utime);
  if (seconds < o.min_seconds)
    throw Failure(seconds_text(seconds) + " of raw samples, expected at least " + seconds_text(o.min_seconds));
  const auto last_running =
      std::find_if(s.rbegin(), s.rend(), [](const raw_sample_t& x) { return x.state == status_t::RUNNING; });
  const double rest =
      kUs * static_cast<double>(s.back().utime - (last_running == s.rend() ? s.front() : *last_running).utime);
  if (rest < o.rest_seconds)
    throw Failure(seconds_text(rest) + " of samples after the last RUNNING tick, expected at least " +
                  seconds_text(o.rest_seconds));
  std::printf("raw log: %zu consecutive ticks over %.1f s, the last %.1f s at rest after the flaps\n", s.size(),
              seconds, rest);
}

}  // namespace heave::e2e
