// vm_can_probe: the third party on vcan0 inside the VM (test/vm/guest.sh, docs/heave-rig.md "Running
// on a real CAN interface"). It opens the bus through heave's own socketcan backend, as heave-rig does.
//   filter  --bus URI --expect ID,... --timeout S   only the expected ids arrive (foreign ones are
//           injected with cansend meanwhile); exit 1 on a foreign frame or a missing expected one
//   monitor --bus URI --duration S                  until SIGTERM or S seconds: every frame's size as
//           the kernel hands it to a CAN FD-enabled raw socket (must be CAN_MTU), and the backend's
//           SO_TIMESTAMP against the time it was read (kernel receive to userspace read)
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "heave/common/can_bus.hpp"

namespace {

constexpr auto kPollSlice = std::chrono::milliseconds(50);  // how often a wait looks at the clock and signals
constexpr double kSettle_s = 0.5;                           // after the last expected id: stragglers

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::int64_t realtime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);  // SO_TIMESTAMP is CLOCK_REALTIME
  return std::int64_t{ts.tv_sec} * 1000000 + ts.tv_nsec / 1000;
}

int run_filter(const std::string& uri, const std::vector<unsigned>& expect, double timeout_s) {
  const auto bus = heave::can::open_bus(uri);
  std::printf("filter: listening on %s\n", uri.c_str());
  std::fflush(stdout);
  std::set<unsigned> missing(expect.begin(), expect.end());
  const double t0 = now_s();
  double done_at = -1;
  int foreign = 0;
  while (now_s() - t0 < timeout_s && (done_at < 0 || now_s() - done_at < kSettle_s)) {
    if (!bus->wait_readable(kPollSlice)) continue;
    can_frame f{};
    while (bus->receive(f)) {
      const bool expected = std::find(expect.begin(), expect.end(), f.can_id) != expect.end();
      std::printf("filter: received 0x%X dlc %u%s\n", f.can_id, unsigned{f.can_dlc}, expected ? "" : "  FOREIGN");
      foreign += expected ? 0 : 1;
      missing.erase(f.can_id);
      if (missing.empty() && done_at < 0) done_at = now_s();
    }
  }
  for (const unsigned id : missing) std::printf("filter: expected 0x%X never arrived\n", id);
  std::printf("filter: %d foreign frames passed the filters, %zu expected ids missing\n", foreign, missing.size());
  return foreign == 0 && missing.empty() ? 0 : 1;
}

// A second, independent reader: a raw socket that accepts CAN FD too, so a frame of any other size
// than CAN_MTU would show as such instead of being dropped by the kernel before the backend saw it.
int open_fd_socket(const std::string& ifname) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
  if (fd < 0) throw std::runtime_error("socket(PF_CAN): " + std::string(std::strerror(errno)));
  const int on = 1;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(ifname.c_str()));
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0 || addr.can_ifindex == 0 ||
      ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw std::runtime_error("CAN FD raw socket on " + ifname + ": " + std::strerror(errno));
  return fd;
}

struct Sizes {
  long long classic = 0, other = 0;
};

void drain_sizes(int fd, Sizes& s) {
  canfd_frame f{};
  for (ssize_t n; (n = ::read(fd, &f, sizeof f)) > 0;) (n == static_cast<ssize_t>(CAN_MTU) ? s.classic : s.other)++;
}

double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

int run_monitor(const std::string& uri, double duration_s) {
  const auto bus = heave::can::open_bus(uri);
  const int fd = open_fd_socket(uri.substr(uri.find(':') + 1));
  std::printf("monitor: listening on %s\n", uri.c_str());
  std::fflush(stdout);
  std::vector<double> latency_us;
  latency_us.reserve(1 << 20);
  long long untimed = 0;
  Sizes sizes;
  const double t0 = now_s();
  while (!g_stop.load() && now_s() - t0 < duration_s) {
    // Waits as the lockstep rig does (poll, then read all): the latency is what its drain sees.
    if (bus->wait_readable(kPollSlice)) {
      can_frame f{};
      while (bus->receive(f)) {
        const std::int64_t read_us = realtime_us(), rx_us = bus->last_rx_time_us();
        if (rx_us == 0)
          ++untimed;
        else
          latency_us.push_back(static_cast<double>(read_us - rx_us));
      }
    }
    drain_sizes(fd, sizes);
  }
  drain_sizes(fd, sizes);
  ::close(fd);
  const auto& st = bus->stats();
  const std::size_t timed = latency_us.size();
  std::printf("monitor: backend frames %llu, malformed %llu; SO_TIMESTAMP on %zu, without %lld\n", st.frames_received,
              st.malformed, timed, untimed);
  std::printf("monitor: kernel sizes: %lld frames of CAN_MTU (%zu bytes), %lld of another size\n", sizes.classic,
              static_cast<std::size_t>(CAN_MTU), sizes.other);
  std::printf("monitor: receive-to-read latency [us] p50 %.0f p99 %.0f max %.0f\n", percentile(latency_us, 0.5),
              percentile(latency_us, 0.99),
              latency_us.empty() ? 0.0 : *std::max_element(latency_us.begin(), latency_us.end()));
  const bool ok = timed > 0 && untimed == 0 && st.malformed == 0 && sizes.classic > 0 && sizes.other == 0;
  return ok ? 0 : 1;
}

unsigned parse_id(const std::string& s) {
  std::size_t used = 0;
  unsigned long id = 0;
  try {
    id = std::stoul(s, &used, 16);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || id > CAN_EFF_MASK)
    throw std::invalid_argument("--expect: '" + s + "' is not a CAN id in hex (e.g. 0x701)");
  return static_cast<unsigned>(id);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vm_can_probe - checks heave's socketcan backend on a kernel CAN interface"};
  app.require_subcommand(1);
  std::string uri = "socketcan:vcan0";
  std::vector<std::string> expect;
  double timeout_s = 10, duration_s = 300;
  auto* f = app.add_subcommand("filter", "only the rig's ids pass the backend's filters");
  f->add_option("--bus", uri)->capture_default_str();
  f->add_option("--expect", expect, "ids that must arrive (hex, e.g. 0x701)")->delimiter(',')->required();
  f->add_option("--timeout", timeout_s, "[s]")->check(CLI::Range(0.1, 600.0))->capture_default_str();
  auto* m = app.add_subcommand("monitor", "frame sizes and SO_TIMESTAMP latency until SIGTERM");
  m->add_option("--bus", uri)->capture_default_str();
  m->add_option("--duration", duration_s, "[s]")->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    if (f->parsed()) {
      std::vector<unsigned> ids;
      for (const auto& s : expect) ids.push_back(parse_id(s));
      return run_filter(uri, ids, timeout_s);
    }
    return run_monitor(uri, duration_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vm_can_probe: %s\n", e.what());
    return 1;
  }
}
