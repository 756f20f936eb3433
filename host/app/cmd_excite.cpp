// heave excite: a short, safe excitation run for system identification (docs/sysid.md §4), over
// LCM against a rig (--lcm-url) or against the in-process simulated rig (--plant / --wing).
// Flags, then heave/sysid's excite_config / excite_in_process, or heave learn's LCM driver.
#include <atomic>
#include <cstdio>
#include <memory>

#include "heave/session/lcm_session.hpp"
#include "heave/session/run_directory.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/sysid/excite.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

struct ExciteCliOptions {
  std::string lcm_url, out, plant, wing, key_file;
  sysid::ExciteOptions excite;
  double noise = 1.0;
};

void excite_over_lcm(const ExciteCliOptions& o, int& exit_code) {
  session::LearnConfig cfg = sysid::excite_config(o.excite, sim::Wing::Rigid);
  cfg.link.lcm_url = o.lcm_url;
  if (!o.key_file.empty()) cfg.link.key_file = std::filesystem::absolute(o.key_file).string();
  std::unique_ptr<session::RunDirectory> dir;
  try {
    dir = session::RunDirectory::create(o.out, cfg);
  } catch (const session::RunDirError& e) {
    throw UsageError(e.what());
  }
  std::printf("heave excite: %d flaps of varied waveforms, then %.0f s at rest; run %s, LCM %s\n", o.excite.flaps,
              o.excite.spin_down_s, o.out.c_str(), o.lcm_url.c_str());
  std::fflush(stdout);
  const std::atomic<bool>& interrupted = stop_on_signals();
  // The spin-down: the session's LCM keeps receiving after the last flap, for the rig's
  // --spin-down seconds, so its HEAVE_RAW continues the flaps' stretch of ticks without a gap.
  auto result = session::run_over_lcm(
      o.lcm_url, cfg.link,
      [&](session::RigPort& port) { return std::make_unique<session::Session>(cfg, dir.get(), port, nullptr); },
      interrupted, o.excite.spin_down_s);
  if (result.ok && result.raw_batches == 0) {  // nothing to fit: say why rather than finish
    result.ok = false;
    result.outcome = "the rig sent no raw samples (HEAVE_RAW) during the excitation: start heave-rig with --raw";
  }
  // Interrupted: the rig was stopped and the log holds every flap before; it fits as it is.
  if (result.ok && !interrupted.load()) dir->mark_finished({result.outcome, dir->checkpoint_flaps()});
  std::printf("heave excite: %s: %s\n", result.ok ? "finished" : "FAILED", result.outcome.c_str());
  if (result.raw_lost > 0)
    std::printf(
        "heave excite: %lld raw samples never arrived (gaps in HEAVE_RAW; heave sysid fits the stretches "
        "between them)\n",
        static_cast<long long>(result.raw_lost));
  exit_code = result.ok ? heave::exit_code::kSuccess : heave::exit_code::kFailure;
}

void excite_in_process(const ExciteCliOptions& o, int& exit_code) {
  sim::PlantConfig plant;
  try {
    plant = sim::choose_plant(o.wing, o.plant);
  } catch (const ConfigError& e) {
    throw UsageError(e.what());
  }
  if (std::filesystem::exists(o.out)) throw UsageError("--out: " + o.out + " exists (expected a new run directory)");
  std::printf("heave excite: %d flaps of varied waveforms, then %.0f s at rest, in-process (%s) -> %s\n",
              o.excite.flaps, o.excite.spin_down_s, o.plant.empty() ? "shipped plant" : o.plant.c_str(), o.out.c_str());
  const sysid::ExciteResult r = sysid::excite_in_process(plant, o.out, o.excite, o.noise);
  std::printf("heave excite: %s: %s (%lld flaps, %.1f s simulated)\n", r.ok ? "finished" : "FAILED", r.outcome.c_str(),
              static_cast<long long>(r.flaps), r.sim_time_s);
  exit_code = r.ok ? heave::exit_code::kSuccess : heave::exit_code::kFailure;
}

}  // namespace

void add_excite_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ExciteCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "excite", "A short, safe excitation run for heave sysid: varied waveforms, then a spin-down at rest");
  cmd->add_option("--lcm-url", o->lcm_url, "the rig over LCM; without it, the in-process simulated rig");
  cmd->add_option("--out", o->out, "new run directory to write")->required();
  cmd->add_option("--flaps", o->excite.flaps, "flaps of varied waveforms (default 60)")->check(CLI::Range(5, 100000));
  cmd->add_option("--spin-down", o->excite.spin_down_s, "seconds at rest after the last flap (default 30)")
      ->check(CLI::Range(0.0, 60.0));
  add_seed_option(cmd, o->excite.seed, "the perturbations' (and the in-process plant's) seed");
  cmd->add_option("--plant", o->plant, "in-process: the plant file of the simulated tank");
  cmd->add_option("--wing", o->wing, "in-process: a shipped wing (rigid, rubber, pitching)");
  cmd->add_option("--noise", o->noise, "in-process: plant noise level (1 = default, 0 = noise-free)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--key-file", o->key_file, "over LCM: the rig's HMAC-SHA256 key (docs/hardening.md)");
  cmd->callback([o, &exit_code] {
    if (!o->lcm_url.empty() && !(o->plant.empty() && o->wing.empty()))
      throw UsageError("--plant and --wing choose the in-process rig; drop them with --lcm-url");
    if (o->lcm_url.empty())
      excite_in_process(*o, exit_code);
    else
      excite_over_lcm(*o, exit_code);
  });
}

}  // namespace heave::cli
