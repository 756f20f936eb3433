// `heave monitor` (docs/monitor.md): a small HTTP server (cpp-httplib) that serves the static page
// built into the binary and pushes MonitorState's updates to it over Server-Sent Events. It is fed
// either live, by its own LCM subscriber thread (HEAVE_TRIAL, HEAVE_STATUS, HEAVE_POLICY, HEAVE_RAW),
// or by a run directory's events.lcmlog, replayed at once and then followed while it grows.
// Its threads never touch the caller's: inside `heave learn --monitor` it shares nothing but the
// process with the session.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "heave/common/error.hpp"
#include "heave/monitor/monitor_state.hpp"
#include "heave/session/config.hpp"

namespace heave::monitor {

class MonitorError : public heave::Error {
 public:
  using heave::Error::Error;
};

inline constexpr const char* kDefaultListen = "127.0.0.1:8080";

struct Channels {
  std::string trial = "HEAVE_TRIAL";
  std::string status = "HEAVE_STATUS";
  std::string policy = "HEAVE_POLICY";
  std::string raw = "HEAVE_RAW";
};

struct MonitorOptions {
  std::string lcm_url;                  // live: subscribe here
  std::filesystem::path run_dir;        // replay: this run directory's events.lcmlog (exactly one of the two)
  std::string listen = kDefaultListen;  // HOST:PORT; port 0 picks a free one
  bool allow_remote = false;            // bind a non-loopback address: the page has no authentication
  Channels channels;
  MonitorSettings settings;  // budget and priming; a replay reads them from the run's config.toml
};

// HOST:PORT split and checked; throws MonitorError naming the text and the form expected.
struct ListenAddress {
  std::string host;
  int port = 0;
  bool loopback = false;  // 127.0.0.0/8, ::1 or localhost
};
ListenAddress parse_listen(const std::string& text);

class Monitor {
 public:
  // Binds, starts the feed and the server, and returns once the page can be fetched. Throws
  // MonitorError: a bad or non-loopback address without allow_remote, a port in use, an LCM URL
  // that does not open, a run directory without events.lcmlog or config.toml.
  explicit Monitor(MonitorOptions options);
  ~Monitor();  // stop()
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  std::string url() const;  // http://HOST:PORT/
  int port() const;
  MonitorCounts counts() const;
  std::int64_t clients_served() const;  // event streams opened so far
  void stop();                          // ends the streams, the server and the feed; idempotent

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Live options for a run of `config` on `lcm_url`: its budget, priming and channels.
MonitorOptions live_options(const std::string& lcm_url, const heave::session::LearnConfig& config);

// The settings a run directory's config.toml gives (budget, priming) and its LCM channels; throws
// MonitorError naming the directory when it is not a run directory.
void read_run_settings(const std::filesystem::path& run_dir, MonitorOptions& options);

}  // namespace heave::monitor
