// heave-sim: the plant and its four CAN devices, standing in for the tank, the wing and the devices.
// For unix:@NAME it is the bus hub (heave-rig connects as a client); socketcan:IFNAME opens the
// real bus (a clear error where the kernel has no AF_CAN). Runs until SIGINT/SIGTERM or --duration.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "heave/canopen/candump.hpp"
#include "heave/common/can_bus.hpp"
#include "heave/common/can_bus_hub.hpp"
#include "heave/common/error.hpp"
#include "heave/common/exit_code.hpp"
#include "heave/sim/device_emulator.hpp"
#include "heave/sim/plant.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/version.hpp"  // HEAVE_VERSION_FULL (cmake/Version.cmake)

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Options {
  std::string bus_uri;
  std::string wing;   // "" = the plant file's wing, or rigid
  std::string plant;  // a plant file (sim/plants/*.toml); "" = the shipped plant of the wing
  std::uint64_t seed = 1;
  double noise = 1.0;
  std::string fault;
  double kick_radps = 0.5;
  double duration_s = 0.0;
  std::string candump;  // every frame sent and received, in candump -l format (docs/can.md)
};

// The symmetric wing has a U = 0 fixed point and the slip ring's friction holds it there: the t = 0
// spin is gone by the end of centering. Nudge a still wing whenever flapping starts, as one would by
// hand in the tank (heave demo does the same at START).
struct HandKick {
  static constexpr double kFlapping_mps = 0.1;  // centering (0.05 m/s) and the ramp stay below this
  static constexpr double kRestart_s = 3.0;     // flapping starts anew after this long below it
  double last_fast_s = -1e9;
  void operator()(heave::sim::Plant& plant, double kick_radps) {
    const heave::sim::Truth t = plant.truth();
    if (std::abs(t.zdot_mps) < kFlapping_mps) return;
    if (t.t_s - last_fast_s > kRestart_s && std::abs(t.wing_rate_radps) < 0.05) plant.kick(kick_radps);
    last_fast_s = t.t_s;
  }
};

// --bus is checked when parsed, so a bad URI is a usage error naming the flag (exit 2).
std::string check_bus_uri(const std::string& uri) {
  const auto colon = uri.find(':');
  const std::string scheme = colon == std::string::npos ? "" : uri.substr(0, colon);
  const bool known = scheme == "unix" || scheme == "socketcan" || scheme == "inproc";
  if (known && colon + 1 < uri.size()) return {};
  return "'" + uri + "' is no bus URI (expected unix:@NAME, socketcan:IFNAME or inproc:NAME)";
}

// --seed: CLI11 alone wraps "-1" to 2^64 - 1.
std::string check_seed(const std::string& text) {
  const bool digits = !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
  if (digits && (text.size() < 20 || text <= "18446744073709551615")) return {};
  return "'" + text + "' is not a seed (expected a whole number from 0 to 18446744073709551615)";
}

std::unique_ptr<heave::can::Bus> open(const std::string& uri) {
  if (uri.rfind("unix:", 0) == 0) return std::make_unique<heave::can::UnixBusHub>(uri.substr(5));
  return heave::can::open_bus(uri);
}

int run(const Options& o) {
  if (!(o.noise >= 0.0)) throw CLI::ValidationError("--noise", "must be >= 0 (0 = noise-free, 1 = default)");
  heave::sim::FaultSpec faults;
  try {
    faults = heave::sim::FaultSpec::parse(o.fault);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError(e.what());
  }
  heave::sim::PlantConfig config = heave::sim::choose_plant(o.wing, o.plant);  // ConfigError: a usage error
  config.seed = o.seed;
  config.noise_level = o.noise;
  config.initial_wing_rate_radps = o.kick_radps;
  heave::sim::Plant plant(config);
  // The recorder outlives the bus that feeds it; its own thread writes the file.
  std::unique_ptr<heave::canopen::CandumpRecorder> candump;
  if (!o.candump.empty()) {
    try {
      candump =
          std::make_unique<heave::canopen::CandumpRecorder>(o.candump, heave::canopen::candump_interface(o.bus_uri));
    } catch (const heave::canopen::CandumpError& e) {
      throw CLI::ValidationError("--candump", e.what());
    }
  }
  std::unique_ptr<heave::can::Bus> bus = open(o.bus_uri);
  if (candump) bus = std::make_unique<heave::canopen::RecordingBus>(std::move(bus), *candump);
  heave::sim::DeviceEmulator devices(plant, *bus, faults, o.seed);
  devices.boot();
  HandKick hand_kick;
  const std::string plant_name = o.plant.empty() ? "shipped" : o.plant;
  std::printf("heave-sim: serving %s (wing %s, plant %s, seed %llu, noise %g)\n", bus->uri().c_str(),
              std::string(heave::sim::wing_name(config.wing)).c_str(), plant_name.c_str(),
              static_cast<unsigned long long>(o.seed), o.noise);
  std::fflush(stdout);
  while (!g_stop) {
    if (bus->wait_readable(std::chrono::milliseconds(100))) devices.poll();
    hand_kick(plant, o.kick_radps);
    if (o.duration_s > 0.0 && devices.sim_time_s() >= o.duration_s) break;
  }
  const auto& s = devices.stats();
  std::fprintf(stderr, "heave-sim: %llu SYNCs, %llu drive commands, %llu frames sent, %llu dropped, %.3f s simulated\n",
               static_cast<unsigned long long>(s.syncs), static_cast<unsigned long long>(s.drive_commands),
               static_cast<unsigned long long>(s.frames_sent), static_cast<unsigned long long>(s.frames_dropped),
               devices.sim_time_s());
  if (candump) {
    candump->stop();
    std::fprintf(stderr, "heave-sim: candump: %llu frames written to %s, %llu dropped%s\n", candump->recorded(),
                 candump->path().c_str(), candump->dropped(), candump->write_failed() ? " (WRITE FAILED)" : "");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"heave-sim - plant simulator and CAN device emulator for the heaving-plate rig"};
  Options o;
  app.add_option("--bus", o.bus_uri, "bus URI: unix:@NAME (this process is the hub) or socketcan:IFNAME")
      ->check(CLI::Validator(check_bus_uri, "URI"));
  app.add_option("--wing", o.wing,
                 "rigid | rubber | pitching: that wing's shipped plant (default rigid, or the --plant file's wing, "
                 "which must agree)");
  app.add_option("--plant", o.plant,
                 "plant file: every physical parameter of the plant (sim/plants/rigid.toml is the shipped rigid "
                 "wing; docs/sim.md §5)");
  app.add_option("--seed", o.seed, "seed of every random draw")
      ->check(CLI::Validator(check_seed, "UINT64"))
      ->capture_default_str();
  app.add_option("--noise", o.noise, "noise level: 0 = none, 1 = default turbulence and sensor noise")
      ->capture_default_str();
  app.add_option("--fault", o.fault,
                 "faults: drop=F,silence=linear|rotary|loadcell|drive,encoder-jump=T:COUNTS,overrange=T,drive-fault=T");
  app.add_option("--kick", o.kick_radps,
                 "wing spin at t = 0 and whenever flapping starts with the wing still [rad/s] (the symmetric rigid "
                 "wing needs one)")
      ->capture_default_str();
  app.add_option("--duration", o.duration_s, "stop after this much simulated time [s] (0 = until signalled)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--candump", o.candump,
                 "write every CAN frame sent and received to FILE in can-utils' candump -l format (by a thread of its "
                 "own)");
  app.set_version_flag("--version", "heave-sim " HEAVE_VERSION_FULL);
  try {
    app.parse(argc, argv);
    // Checked here, not by ->required(): --version and --help need no bus.
    if (o.bus_uri.empty()) throw CLI::RequiredError("--bus (unix:@NAME or socketcan:IFNAME)");
  } catch (const CLI::ParseError& e) {
    // --help/--version print and succeed; every usage error is exit 2 (heave/common/exit_code.hpp)
    return app.exit(e) == 0 ? heave::exit_code::kSuccess : heave::exit_code::kUsage;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    return run(o);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? heave::exit_code::kSuccess : heave::exit_code::kUsage;
  } catch (const heave::ConfigError& e) {  // --wing / --plant: an unknown wing, a bad plant file
    std::fprintf(stderr, "heave-sim: %s\n", e.what());
    return heave::exit_code::kUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "heave-sim: %s\n", e.what());
    return heave::exit_code::kFailure;
  }
}
