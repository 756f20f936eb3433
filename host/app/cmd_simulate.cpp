// heave simulate: run a waveform on the simulated plant and print one record per flap (flap, reward,
// both reward integrals, mean forward speed, chord Reynolds number). --prescribed imposes z exactly
// (heave::sim::run_prescribed); without it the waveform runs through the firmware's controller
// (heave::simrig::run_closed_loop). Output is stable: other tools parse it.
#include <cstdio>
#include <memory>
#include <string>

#include "heave/common/waveform.hpp"
#include "heave/rig/config.hpp"
#include "heave/sim/plant.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/sim/prescribed_run.hpp"
#include "heave/simrig/closed_loop.hpp"

#include "commands.hpp"

namespace heave::cli {

namespace {

struct SimulateOptions {
  std::string wing;   // "" = the plant file's wing, or rigid
  std::string plant;  // a plant file; "" = the shipped plant of the wing
  std::string preset;
  std::string params;
  double period_s = rig_spec::kNominalPeriod_s;
  double amplitude_m = rig_spec::kNominalAmplitude_m;
  int flaps = 10;
  int warmup_flaps = 0;
  std::uint64_t seed = 1;
  double noise = 1.0;
  double kick_radps = 0.5;
  bool prescribed = false;
  bool json = false;
  std::string rig_config;  // closed loop: heave-rig's TOML config (default: its built-in defaults)
};

Waveform::Params shape_from(const SimulateOptions& o) {
  if (!o.preset.empty()) {
    const auto pr = parse_preset(o.preset);
    if (!pr) throw UsageError("--preset: unknown preset '" + o.preset + "' (expected sine, square or triangle)");
    return Waveform::preset_params(*pr);
  }
  if (o.params.empty()) throw UsageError("give --preset NAME or --params a,b,c,d,e");
  const auto v = parse_list(o.params, "--params");
  if (v.size() != Waveform::kNumParams)
    throw UsageError("--params: got " + std::to_string(v.size()) + " values, expected exactly 5 (knots 1..5)");
  Waveform::Params p{};
  std::copy(v.begin(), v.end(), p.begin());
  return p;
}

void check(const SimulateOptions& o, const Waveform& w) {
  if (!(o.period_s > 0.0)) throw UsageError("--period: must be > 0 s (the rig runs 0.25 s .. 10 s)");
  if (!(o.amplitude_m > 0.0) || o.amplitude_m > rig_spec::kYokeRadius_m)
    throw UsageError("--amplitude: " + std::to_string(o.amplitude_m) + " m is outside (0, " +
                     std::to_string(rig_spec::kYokeRadius_m) + "] m, the yoke's reach");
  if (o.flaps < 1) throw UsageError("--flaps: must be >= 1");
  if (o.warmup_flaps < 0) throw UsageError("--warmup: must be >= 0");
  if (!(o.noise >= 0.0)) throw UsageError("--noise: must be >= 0 (0 = noise-free, 1 = default)");
  // As heave waveform: a shape the rig would refuse is exit 3, not a usage error.
  if (!w.well_formed()) throw PolicyInvalid("the waveform is invalid: its shape is all zero or not finite");
  // The prescribed plant does not enforce the rig's speed/acceleration limits; say when they are broken.
  for (const auto& v : w.validate(WaveformLimits{}))
    std::fprintf(stderr, "heave simulate: warning: %s\n", v.message.c_str());
}

void print(const sim::FlapRecord& r, bool json) {
  if (json) {
    std::printf(
        "{\"flap\": %d, \"reward\": %.17g, \"distance_m\": %.17g, \"work_J\": %.17g, "
        "\"mean_speed_mps\": %.17g, \"reynolds\": %.17g, \"flags\": %u}\n",
        r.flap, r.reward, r.distance_m, r.work_J, r.mean_speed_mps, r.reynolds, r.flags);
  } else {
    std::printf("%6d %12.6g %12.6g %12.6g %14.6g %10.1f %5u\n", r.flap, r.reward, r.distance_m, r.work_J,
                r.mean_speed_mps, r.reynolds, r.flags);
  }
}

void run(const SimulateOptions& o) {
  sim::PlantConfig config;
  try {
    config = sim::choose_plant(o.wing, o.plant);
  } catch (const ConfigError& e) {  // an unknown wing or a bad plant file is a usage error, as in heave learn
    throw UsageError(e.what());
  }
  const Waveform w(shape_from(o), o.period_s, o.amplitude_m);
  check(o, w);
  config.seed = o.seed;
  config.noise_level = o.noise;
  std::vector<sim::FlapRecord> records;
  if (o.prescribed) {
    records = sim::run_prescribed(config, w, {o.flaps, o.warmup_flaps, o.kick_radps});
  } else {  // closed loop through the firmware core (heave/simrig/closed_loop.hpp)
    rig::RigConfig rig_cfg;
    try {
      if (!o.rig_config.empty()) rig_cfg = rig::load_config(o.rig_config);
    } catch (const ConfigError& e) {
      throw UsageError(std::string("--rig-config: ") + e.what());
    }
    try {
      records = simrig::run_closed_loop(config, rig_cfg, w, o.flaps, o.warmup_flaps, o.kick_radps);
    } catch (const simrig::PolicyRejected& e) {
      throw PolicyInvalid(e.what());
    }
  }
  if (!o.json)
    std::printf("%6s %12s %12s %12s %14s %10s %5s\n", "flap", "reward", "distance_m", "work_J", "mean_speed_mps",
                "reynolds", "flags");
  for (const auto& r : records) print(r, o.json);
}

}  // namespace

void add_simulate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand("simulate", "Run a waveform on the simulated plant; one record per flap");
  cmd->add_option("--wing", o->wing,
                  "rigid | rubber | pitching: that wing's shipped plant (default rigid, or the --plant file's wing, "
                  "which must agree)");
  cmd->add_option("--plant", o->plant, "plant file: every physical parameter of the plant (docs/sim.md §5)");
  auto* preset = cmd->add_option("--preset", o->preset, "sine | square | triangle");
  auto* params = cmd->add_option("--params", o->params, "five shape parameters a,b,c,d,e (knots 1..5)");
  preset->excludes(params);
  cmd->add_option("--period", o->period_s, "period T [s]")->capture_default_str();
  cmd->add_option("--amplitude", o->amplitude_m, "peak |z| [m]")->capture_default_str();
  cmd->add_option("--flaps", o->flaps, "flaps to record")->capture_default_str();
  cmd->add_option("--warmup", o->warmup_flaps, "flaps run first and not recorded")->capture_default_str();
  add_seed_option(cmd, o->seed, "seed of every random draw");
  cmd->add_option("--noise", o->noise, "noise level: 0 = none, 1 = default")->capture_default_str();
  cmd->add_option("--kick", o->kick_radps, "wing spin given at t = 0 [rad/s]")->capture_default_str();
  cmd->add_flag("--prescribed", o->prescribed, "impose z, z-dot, z-ddot exactly (no controller)");
  cmd->add_flag("--json", o->json, "one JSON object per flap per line");
  cmd->add_option("--rig-config", o->rig_config, "closed loop: heave-rig TOML config (firmware/config/rig.toml)")
      ->check(CLI::ExistingFile);
  cmd->footer(
      "flags: a sum of trial_t's (docs/design.md §3.3): 1 POLICY_CHANGED, 2 POLICY_LATE, 4 SATURATED, 8 NO_ENERGY,\n"
      "16 LOST_SAMPLES, 32 TRANSIENT. Exit 3: the rig (or the host's check) refuses the waveform.");
  cmd->callback([o, &exit_code] {
    run(*o);
    exit_code = 0;
  });
}

}  // namespace heave::cli
