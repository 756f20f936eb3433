// heave-rig: the rig firmware. Thin main: parse, load and validate the config (a bad one stops here,
// before anything moves), open the bus and LCM, run the loop until SIGINT/SIGTERM, stop safely.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "heave/auth/auth.hpp"
#include "heave/canopen/candump.hpp"
#include "heave/common/can_bus.hpp"
#include "heave/common/exit_code.hpp"
#include "heave/rig/config.hpp"
#include "heave/rig/io/control_loop.hpp"
#include "heave/rig/io/lcm_link.hpp"
#include "heave/rig/rig_core.hpp"
#include "heave/version.hpp"  // HEAVE_VERSION_FULL: version and git revision (cmake/Version.cmake)

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }  // lock-free atomic store: async-signal-safe

struct Args {
  std::string config, bus = "unix:@heave", lcm_url = heave::rig::io::kDefaultLcmUrl, clock = "realtime";
  std::string key_file;      // HMAC key: only signed policies/commands pass (docs/hardening.md)
  std::string replay_state;  // the replay guard's state file (survives restarts)
  std::string candump;       // every frame sent and received, in candump -l format (docs/can.md)
  bool wait_policy = false, raw = false, no_mlock = false, allow_unsigned = false;
  double jitter_soak_s = 0.0;
  double wait_policy_timeout_s = 10.0;
  int rt_priority = 0, cpu = -1;
};

void print_soak(const heave::rig::io::ControlLoop& loop, double seconds) {
  const auto w = loop.wake_latency_total(), c = loop.compute_total();
  std::printf("jitter soak: %.1f s, %lld ticks\n", seconds, static_cast<long long>(w.count));
  std::printf("wake-up latency [us]: p50 %.0f  p99 %.0f  max %.1f\n", w.p50_us, w.p99_us, w.max_us);
  std::printf("tick compute [us]:    p50 %.0f  p99 %.0f  max %.1f\n", c.p50_us, c.p99_us, c.max_us);
  std::printf("deadline misses: %lld\n", static_cast<long long>(loop.deadline_misses()));
}

// The file's config, or the defaults (checked the same way) without --config.
heave::rig::RigConfig rig_config(const Args& a) {
  if (!a.config.empty()) return heave::rig::load_config(a.config);
  heave::rig::RigConfig defaults;
  heave::rig::validate_config(defaults);
  return defaults;
}

int run(const Args& a) {
  using namespace heave::rig;
  using namespace heave::rig::io;
  // Everything that can be wrong with the setup is found before the first tick.
  const RigConfig cfg = rig_config(a);
  LoopOptions lo;
  lo.clock = a.clock == "lockstep" ? ClockMode::Lockstep : ClockMode::Realtime;
  lo.wait_policy = a.wait_policy;
  lo.wait_policy_timeout = std::chrono::milliseconds(std::lround(a.wait_policy_timeout_s * 1000.0));
  lo.lock_memory = !a.no_mlock;
  lo.rt_priority = a.rt_priority;
  lo.cpu = a.cpu;
  lo.duration_s = a.jitter_soak_s;
  LcmLinkOptions link_opt;
  link_opt.url = a.lcm_url;
  link_opt.status_rate_hz = cfg.link.status_rate_hz;
  link_opt.publish_raw = a.raw;
  const std::string key_file = a.key_file.empty() ? cfg.link.key_file : a.key_file;  // --key-file wins
  if (!key_file.empty()) {  // before the bus opens: a bad key stops the rig before anything moves
    link_opt.key = heave::auth::load_key_file(key_file);  // refuses a group/other-readable file
    std::cerr << "heave-rig: host link authenticated: HMAC-SHA256 key " << link_opt.key->fingerprint() << " from "
              << key_file << "\n";
    if (!a.replay_state.empty()) {
      link_opt.replay_guard = heave::rig::io::ReplayGuard(a.replay_state);  // a damaged file stops it here
      std::cerr << "heave-rig: replay guard kept in " << a.replay_state << "\n";
    }
  } else {
    // Secure by default (docs/hardening.md): without a key anyone on the LCM network drives the
    // motor, so running unsigned must be asked for.
    if (!a.allow_unsigned && !cfg.link.allow_unsigned) {
      std::cerr << "heave-rig: refusing to start: no key configured. Set link.key_file in the config or pass "
                   "--key-file FILE (heave keygen --out FILE writes one; the package makes /etc/heave/rig.key), or, to "
                   "accept unsigned policies and commands from anyone on the LCM network on purpose, set "
                   "link.allow_unsigned = true or pass --allow-unsigned (docs/hardening.md)\n";
      return heave::exit_code::kUsage;
    }
    if (!a.replay_state.empty())  // the package passes it always; without a key there is no guard
      std::cerr << "heave-rig: --replay-state ignored: no key, and the guard checks signed messages only\n";
    std::cerr << "heave-rig: WARNING: NO KEY CONFIGURED, UNSIGNED OPERATION ALLOWED ("
              << (a.allow_unsigned ? "--allow-unsigned" : "link.allow_unsigned = true")
              << "): this rig ACCEPTS UNSIGNED POLICIES AND COMMANDS from anyone on the LCM network; set "
                 "link.key_file or pass --key-file (docs/hardening.md)\n";
  }
  // The recorder outlives the bus that feeds it; the tick only queues frames to its writer thread.
  std::unique_ptr<heave::canopen::CandumpRecorder> candump;
  if (!a.candump.empty())
    candump = std::make_unique<heave::canopen::CandumpRecorder>(a.candump, heave::canopen::candump_interface(a.bus));
  std::unique_ptr<heave::can::Bus> bus = heave::can::open_bus(a.bus);
  if (candump) bus = std::make_unique<heave::canopen::RecordingBus>(std::move(bus), *candump);
  RigCore core(cfg);
  ControlLoop loop(core, *bus, lo);
  LcmLink link(core, link_opt, [&loop](heave::status_t& st) {
    loop.decorate_status(st);
    st.version = "heave-rig " HEAVE_VERSION_FULL;
  });

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (lo.clock == ClockMode::Realtime)
    if (const std::string w = loop.setup_realtime(); !w.empty()) std::cerr << "heave-rig: warning: " << w << "\n";
  std::cerr << "heave-rig: bus " << bus->uri() << ", LCM " << a.lcm_url << ", clock " << a.clock
            << (a.wait_policy ? " (wait-policy)" : "") << "\n";
  loop.set_link_wakeup(&link.wakeup());
  link.start();
  const bool safe = loop.run(g_stop);
  link.stop();
  if (a.jitter_soak_s > 0) print_soak(loop, a.jitter_soak_s);
  if (lo.clock == ClockMode::Lockstep) {  // what bounds the simulated-time ratio (docs/benchmarks.md)
    const TimingSummary it = loop.compute_total();
    std::cerr << "heave-rig: lockstep step (tick + the devices' answer) p50 " << it.p50_us << " us, p99 " << it.p99_us
              << " us, max " << it.max_us << " us\n";
  }
  if (const TimingSummary rx = loop.rx_to_tick_total(); rx.count > 0)
    std::cerr << "heave-rig: receive-to-tick latency (SO_TIMESTAMP to the tick) p50 " << rx.p50_us << " us, p99 "
              << rx.p99_us << " us, max " << rx.max_us << " us over " << rx.count << " ticks\n";
  if (candump) {
    candump->stop();
    std::cerr << "heave-rig: candump: " << candump->recorded() << " frames written to " << candump->path() << ", "
              << candump->dropped() << " dropped" << (candump->write_failed() ? " (WRITE FAILED)" : "") << "\n";
  }
  if (core.dropped_raw() > 0 || core.dropped_trials() > 0)
    std::cerr << "heave-rig: " << core.dropped_raw() << " raw samples and " << core.dropped_trials()
              << " trials dropped: their queues to the LCM thread were full (with --raw, a lockstep clock can "
                 "outrun it; the lab's realtime clock does not)\n";
  std::cerr << "heave-rig: stopped after " << core.ticks() << " ticks, drive "
            << (core.drive_disabled() ? "disabled" : "ENABLED") << (safe ? "" : " (safe stop timed out)") << "\n";
  // One exit-code table for all three programs (heave/common/exit_code.hpp).
  if (!safe) return heave::exit_code::kTimeout;
  return core.drive_disabled() ? heave::exit_code::kSuccess : heave::exit_code::kFailure;
}

// --bus is checked when parsed, so a bad URI is a usage error naming the flag (exit 2).
std::string check_bus_uri(const std::string& uri) {
  const auto colon = uri.find(':');
  const std::string scheme = colon == std::string::npos ? "" : uri.substr(0, colon);
  const bool known = scheme == "unix" || scheme == "socketcan" || scheme == "inproc";
  if (known && colon + 1 < uri.size()) return {};
  return "'" + uri + "' is no bus URI (expected socketcan:IFNAME, unix:@NAME or inproc:NAME)";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"heave-rig - firmware of the heaving-plate learning rig (1 kHz control over CAN, LCM host link)"};
  Args a;
  app.add_option("--config", a.config, "rig TOML config (calibration, gains, limits); see firmware/config/rig.toml")
      ->check(CLI::ExistingFile);
  app.add_option("--bus", a.bus, "CAN bus: socketcan:IFNAME | unix:@NAME (heave-sim) | inproc:NAME")
      ->check(CLI::Validator(check_bus_uri, "URI"))
      ->capture_default_str();
  app.add_option("--lcm-url", a.lcm_url, "LCM provider URL")->capture_default_str();
  app.add_option("--clock", a.clock, "realtime: 1 kHz wall clock; lockstep: tick as soon as the devices answer")
      ->check(CLI::IsMember({"realtime", "lockstep"}))
      ->capture_default_str();
  app.add_flag("--wait-policy", a.wait_policy, "lockstep: wait at each boundary for the host's next policy");
  auto* wait_timeout = app.add_option("--wait-policy-timeout", a.wait_policy_timeout_s,
                                      "--wait-policy gives up after this many seconds of wall time (the period "
                                      "repeats, POLICY_LATE)")
                           ->check(CLI::Range(0.001, 3600.0))
                           ->capture_default_str();
  app.add_option("--jitter-soak", a.jitter_soak_s,
                 "run the realtime loop this many seconds, then print wake-up latency p50/p99/max and misses")
      ->check(CLI::Range(0.001, 86400.0));
  app.add_option("--rt-priority", a.rt_priority, "SCHED_FIFO priority, 0 = off (max 49: below IRQ threads)")
      ->check(CLI::Range(0, heave::rig::io::kMaxRtPriority));
  app.add_option("--cpu", a.cpu, "pin the control thread to this CPU (-1 = no affinity)")->check(CLI::Range(-1, 1023));
  app.add_option("--key-file", a.key_file,
                 "hex HMAC-SHA256 key (mode 600): accept only policies/commands signed with it")
      ->check(CLI::ExistingFile);
  app.add_flag("--allow-unsigned", a.allow_unsigned,
               "run without a key, accepting UNSIGNED policies/commands from anyone on the LCM network "
               "(else heave-rig refuses to start without --key-file or link.key_file)");
  app.add_option("--replay-state", a.replay_state,
                 "with a key: keep the replay guard in this file, so a message recorded before a restart is "
                 "refused after it (created if missing; /var/lib/heave-rig/replay-guard in the package)");
  app.add_option("--candump", a.candump,
                 "write every CAN frame sent and received to FILE in can-utils' candump -l format (written by a "
                 "thread of its own, never by the 1 kHz tick)");
  app.add_flag("--raw", a.raw, "publish HEAVE_RAW (every tick's samples) for logging");
  app.add_flag("--no-mlock", a.no_mlock, "skip mlockall (tests; not for the rig)");
  app.set_version_flag("--version", "heave-rig " HEAVE_VERSION_FULL);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help/--version print and succeed; every usage error is exit 2
  }
  if (wait_timeout->count() > 0 && !a.wait_policy) {
    std::cerr << "heave-rig: --wait-policy-timeout applies only with --wait-policy\n";
    return 2;
  }
  if (a.wait_policy && a.clock != "lockstep") {
    std::cerr << "heave-rig: --wait-policy needs --clock lockstep (a realtime rig cannot pause the tank)\n";
    return 2;
  }
  if (a.jitter_soak_s > 0 && a.clock != "realtime") {
    std::cerr << "heave-rig: --jitter-soak measures the realtime clock; drop --clock lockstep\n";
    return 2;
  }
  try {
    return run(a);
  } catch (const heave::auth::AuthError& e) {
    std::cerr << "heave-rig: bad key: " << e.what() << "\n";
    return 2;
  } catch (const heave::rig::ConfigError& e) {
    std::cerr << "heave-rig: bad config: " << e.what() << "\n";
    return 2;
  } catch (const heave::canopen::CandumpError& e) {  // --candump FILE cannot be written
    std::cerr << "heave-rig: --candump: " << e.what() << "\n";
    return 2;
  } catch (const heave::rig::io::ReplayStateError& e) {
    std::cerr << "heave-rig: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "heave-rig: " << e.what() << "\n";
    return 1;
  }
}
