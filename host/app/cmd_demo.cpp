// heave demo: the embedded default. One process, no network: the plant, the four emulated CAN
// devices and the firmware core (RigCore in lockstep over an in-process bus) with the learner on
// top, a full online learning run (thesis ch. 5), a summary and a run directory with plots.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>

#include "heave/bench/yardsticks.hpp"
#include "heave/learning/weight_perturbation.hpp"
#include "heave/session/plot.hpp"
#include "heave/session/progress.hpp"
#include "heave/session/run_directory.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/simrig/session_rig.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

struct DemoOptions {
  std::string wing;   // "" = the plant file's wing, or rigid
  std::string plant;  // a plant file; "" = the shipped plant of the wing
  std::string start = "sine";
  int flaps = 1000;
  std::uint64_t seed = 1;
  std::string out;
  bool json = false;
  bool no_plot = false;
  double noise = 1.0;
  std::string baseline = "online";
  double sigma = 0.05;
};

std::string default_out(const DemoOptions& o, sim::Wing wing) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::gmtime(&now));
  return "runs/demo-" + std::string(sim::wing_name(wing)) + "-" + o.start + "-seed" + std::to_string(o.seed) + "-" +
         stamp;
}

std::string knots_text(const Waveform& w, const char* sep) {
  std::string s;
  for (double k : w.normalized_params()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.4f", s.empty() ? "" : sep, k);
    s += buf;
  }
  return s;
}

void run_demo(const DemoOptions& o, int& exit_code) {
  sim::PlantConfig plant;
  try {
    plant = sim::choose_plant(o.wing, o.plant);
  } catch (const ConfigError& e) {  // an unknown wing or a bad plant file is a usage error, as in heave learn
    throw UsageError(e.what());
  }
  const sim::Wing wing = plant.wing;
  const std::string wing_name(sim::wing_name(wing));
  const auto start = parse_preset(o.start);
  if (!start) throw UsageError("--start: unknown waveform '" + o.start + "' (expected sine, square or triangle)");
  if (o.flaps < 2) throw UsageError("--flaps: " + std::to_string(o.flaps) + " (expected at least 2)");
  if (!(o.noise >= 0.0)) throw UsageError("--noise: expected >= 0 (0 = noise-free, 1 = default)");
  try {
    learning::parse_baseline_mode(o.baseline);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--baseline: ") + e.what());
  }
  if (!(o.sigma > 0.0 && o.sigma < 1.0)) throw UsageError("--sigma: expected 0 < sigma < 1 (relative to the knots)");
  session::LearnConfig cfg;
  cfg.run_id = static_cast<std::int64_t>(o.seed);
  cfg.policy.period_s = wing == sim::Wing::Pitching ? rig_spec::kPitchingPeriod_s : rig_spec::kNominalPeriod_s;
  cfg.policy.amplitude_m = rig_spec::kNominalAmplitude_m;
  cfg.policy.start = Waveform::preset_params(*start);
  cfg.policy.start_name = o.start;
  cfg.learner.seed = o.seed;
  cfg.learner.baseline = o.baseline;
  cfg.learner.sigma = o.sigma;
  cfg.stop.max_flaps = o.flaps;
  // link.* stay the defaults although the demo uses no LCM: its config.toml is a config `heave learn
  // --config` runs as it is, on a rig (the in-process rig is noted in session.log).
  const std::string out = o.out.empty() ? default_out(o, wing) : o.out;
  std::unique_ptr<session::RunDirectory> dir;
  try {
    dir = session::RunDirectory::create(out, cfg);
  } catch (const session::RunDirError& e) {
    throw UsageError(e.what());
  }
  dir->set_durable(false);
  // heave plot reads the wing from this note, so runs of different wings are never averaged.
  dir->note("plant: wing " + wing_name + (o.plant.empty() ? ", shipped plant" : ", plant file " + o.plant) +
            "; heave demo: the rig is in-process, no LCM");
  std::FILE* info = o.json ? stderr : stdout;
  std::fprintf(info,
               "heave demo: %s wing (plant %s) from a %s, %d flaps, seed %llu -> %s\n"
               "  plant + emulated CAN devices + firmware core (RigCore, lockstep) + learner, one process\n",
               wing_name.c_str(), o.plant.empty() ? "shipped" : o.plant.c_str(), o.start.c_str(), o.flaps,
               static_cast<unsigned long long>(o.seed), out.c_str());
  session::ProgressPrinter printer(stderr, session::is_terminal(stderr), 100, false);
  simrig::SessionRigOptions ro;
  ro.wing = wing;
  ro.plant = plant;
  ro.seed = o.seed;
  ro.noise_level = o.noise;
  simrig::SessionRig rig(ro);
  session::Session s(cfg, dir.get(), rig, &printer);
  const auto t0 = std::chrono::steady_clock::now();
  // Priming's flaps come before the budget's (docs/design.md §6.2).
  const bool in_time = rig.run(s, cfg.policy.period_s * (2.0 * o.flaps + cfg.priming.max_flaps + 200.0));
  printer.finish();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const Waveform w0(cfg.policy.start, cfg.policy.period_s, cfg.policy.amplitude_m);
  const Waveform wf = s.mean_waveform();
  const Waveform tri = Waveform::from_preset(Preset::Triangle, cfg.policy.period_s, cfg.policy.amplitude_m);
  const double r0 = bench::noise_free_reward(plant, w0), rf = bench::noise_free_reward(plant, wf);
  const double d_tri = shape_distance(wf, tri), d_start = shape_distance(wf, w0), d0_tri = shape_distance(w0, tri);
  std::vector<std::filesystem::path> pngs;
  std::string plot_error;
  if (!o.no_plot) {
    try {
      // Reference lines: the start's and the triangle's noise-free rewards, and the final mean's.
      session::PlotOptions po;
      po.references = {{o.start + " (start), noise-free", r0},
                       {"final mean, noise-free", rf},
                       {"triangle, noise-free", bench::noise_free_reward(plant, tri)}};
      pngs = session::plot_runs({dir->path()}, dir->path(), po);
    } catch (const session::PlotError& e) {
      plot_error = e.what();
    }
  }
  const bool ok = in_time && s.phase() == session::Session::Phase::Done;
  if (ok) dir->mark_finished({s.outcome(), s.progress().flaps});  // as heave learn's (docs/design.md §6.3)
  if (o.json) {
    std::printf(
        "{\"wing\": \"%s\", \"start\": \"%s\", \"baseline\": \"%s\", \"sigma\": %g, \"seed\": %llu, "
        "\"flaps\": %lld, \"trials\": %lld, "
        "\"ok\": %s, \"outcome\": \"%s\", \"initial_reward\": %.9g, \"final_reward\": %.9g, "
        "\"final_knots\": [%s], \"distance_to_triangle\": %.6g, \"distance_from_start\": %.6g, "
        "\"start_distance_to_triangle\": %.6g, \"sim_time_s\": %.3f, \"wall_time_s\": %.3f, \"run_dir\": \"%s\", "
        "\"priming_flaps\": %lld}\n",
        wing_name.c_str(), o.start.c_str(), o.baseline.c_str(), o.sigma, static_cast<unsigned long long>(o.seed),
        static_cast<long long>(s.progress().flaps), static_cast<long long>(s.progress().trials), ok ? "true" : "false",
        s.outcome().c_str(), r0, rf, knots_text(wf, ", ").c_str(), d_tri, d_start, d0_tri, rig.sim_time_s(), wall_s,
        dir->path().c_str(), static_cast<long long>(s.progress().priming_flaps));
  } else {
    std::printf(
        "\nsummary (rewards noise-free, z prescribed, steady state)\n"
        "  outcome              %s%s\n"
        "  flaps / trials       %lld / %lld in %.0f s simulated, %.1f s wall (+ %lld priming flaps)\n"
        "  initial reward       %.4f  (%s)\n"
        "  final reward         %.4f  (mean policy, %+.1f %%)\n"
        "  final knots          %s  (peak-normalised)\n"
        "  distance to triangle %.4f  (start: %.4f)\n"
        "  distance from start  %.4f\n"
        "  run directory        %s\n",
        s.outcome().c_str(), ok ? "" : "  [FAILED]", static_cast<long long>(s.progress().flaps),
        static_cast<long long>(s.progress().trials), rig.sim_time_s(), wall_s,
        static_cast<long long>(s.progress().priming_flaps), r0, o.start.c_str(), rf, 100.0 * (rf - r0) / r0,
        knots_text(wf, " ").c_str(), d_tri, d0_tri, d_start, dir->path().c_str());
    for (const auto& p : pngs) std::printf("  plot                 %s\n", p.c_str());
  }
  if (!plot_error.empty()) std::fprintf(stderr, "heave demo: no plots: %s\n", plot_error.c_str());
  exit_code = ok ? 0 : 1;
}

}  // namespace

void add_demo_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand("demo", "Learn a flapping gait online on a simulated rig, all in one process");
  cmd->add_option("--wing", o->wing,
                  "rigid | rubber | pitching: that wing's shipped plant (default rigid, or the --plant file's wing, "
                  "which must agree)");
  cmd->add_option("--plant", o->plant, "plant file: every physical parameter of the plant (docs/sim.md §5)");
  cmd->add_option("--start", o->start, "start waveform: sine | square | triangle")->capture_default_str();
  cmd->add_option("--flaps", o->flaps, "flap budget (one flap per trial)")->capture_default_str();
  add_seed_option(cmd, o->seed, "seed of the learner and the plant");
  cmd->add_option("--out", o->out, "run directory to write (default runs/demo-WING-START-seedS-TIME)");
  cmd->add_option("--noise", o->noise, "plant noise level: 0 = none, 1 = default")->capture_default_str();
  cmd->add_option("--baseline", o->baseline,
                  "learner baseline: online (the thesis') | episodic | antithetic (pairs w+z, w-z; use with "
                  "--sigma 0.1, docs/benchmarks.md)")
      ->capture_default_str();
  cmd->add_option("--sigma", o->sigma, "perturbation size per knot (learner.sigma)")->capture_default_str();
  cmd->add_flag("--json", o->json, "print the summary as one JSON object");
  cmd->add_flag("--no-plot", o->no_plot, "skip the PNGs");
  cmd->callback([o, &exit_code] { run_demo(*o, exit_code); });
}

}  // namespace heave::cli
