// heave demo: the embedded default. One process, no network: the plant, the four emulated CAN
// devices and the firmware core (RigCore in lockstep over an in-process bus) with the learner on
// top, a full online learning run (thesis ch. 5), a summary and a run directory with plots.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <optional>
#include <stdexcept>

#include "heave/bench/model_prior.hpp"
#include "heave/bench/optimum_tracker.hpp"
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
  double max_step = learning::kDefaultMaxStep;  // learner.max_step: the step cap, 0 = none
  std::string prior;                            // a model's plant file: start from its optimum (docs/design.md §6.5)
  double prior_trials = learning::kDefaultPriorTrials;
  bool track_optimum = false;  // report flaps to 95 % of the plant's optimum (implied by --prior)
};

// The true plant's optimum and, with --prior, the model's: solved before the first flap.
struct DemoPriors {
  std::optional<bench::ModelPrior> truth, model;
  double model_solve_s = 0.0;
};

DemoPriors solve_priors(const DemoOptions& o, const sim::PlantConfig& plant, session::LearnConfig& cfg) {
  DemoPriors p;
  if (o.prior.empty() && !o.track_optimum) return p;
  // The truth from the config's own start, so runs with and without a prior aim at one optimum.
  p.truth = bench::solve_model_prior(plant, cfg);
  if (o.prior.empty()) return p;
  cfg.prior.trust_trials = o.prior_trials;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    p.model = bench::prior_from_file(o.prior, cfg);
  } catch (const ConfigError& e) {
    throw UsageError(std::string("--prior: ") + e.what());
  }
  p.model_solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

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

// The mean's noise-free fraction of the true optimum at the start and after every trial.
constexpr const char* kTraceFile = "optimum_trace.csv";

void write_trace(const bench::OptimumTracker& t, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path.string() + ": cannot write the trace");
  std::fprintf(f, "flaps,fraction_of_optimum\n");
  for (const auto& p : t.points()) std::fprintf(f, "%lld,%.9g\n", static_cast<long long>(p.flaps), p.fraction);
  std::fclose(f);
}

std::string optimum_json(const DemoOptions& o, const DemoPriors& p, const std::optional<bench::OptimumTracker>& t) {
  if (!p.truth) return {};
  char buf[512];
  const auto reached = t->flaps_to_target();
  std::snprintf(buf, sizeof buf, ", \"true_optimum\": %.9g, \"flaps_to_95\": %lld%s", p.truth->reward,
                reached ? static_cast<long long>(*reached) : -1LL, p.model ? "," : "");
  std::string out = buf;
  if (p.model) {
    std::snprintf(
        buf, sizeof buf,
        " \"prior\": \"%s\", \"prior_model_reward\": %.9g, \"prior_evaluations\": %d, \"prior_solve_s\": %.3f",
        o.prior.c_str(), p.model->reward, p.model->optimiser_evaluations + p.model->difference_evaluations,
        p.model_solve_s);
    out += buf;
  }
  return out;
}

std::string optimum_text(const DemoPriors& p, const std::optional<bench::OptimumTracker>& t) {
  if (!p.truth) return {};
  const auto reached = t->flaps_to_target();
  const std::string when = reached ? "after " + std::to_string(*reached) + " flaps" : "not reached";
  char buf[256];
  std::snprintf(buf, sizeof buf, "  true optimum         %.4f  (95 %% of it: %s)\n", p.truth->reward, when.c_str());
  return buf;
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
  if (!(o.max_step >= 0.0 && std::isfinite(o.max_step)))
    throw UsageError("--max-step: expected >= 0 perturbations per update (0 = no cap, eq. 4.1 as written)");
  session::LearnConfig cfg;
  cfg.run_id = static_cast<std::int64_t>(o.seed);
  cfg.policy.period_s = wing == sim::Wing::Pitching ? rig_spec::kPitchingPeriod_s : rig_spec::kNominalPeriod_s;
  cfg.policy.amplitude_m = rig_spec::kNominalAmplitude_m;
  cfg.policy.start = Waveform::preset_params(*start);
  cfg.policy.start_name = o.start;
  cfg.learner.seed = o.seed;
  cfg.learner.baseline = o.baseline;
  cfg.learner.sigma = o.sigma;
  cfg.learner.max_step = o.max_step;
  cfg.stop.max_flaps = o.flaps;
  if (!(o.prior_trials > 0.0)) throw UsageError("--prior-trials: expected > 0 trials (n0 of the weight 1/(1 + n/n0))");
  const DemoPriors priors = solve_priors(o, plant, cfg);
  const std::string start_name = priors.model ? "prior" : o.start;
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
  if (priors.model) dir->write_prior(bench::to_toml(*priors.model, o.prior));
  // heave plot reads the wing from this note, so runs of different wings are never averaged.
  dir->note("plant: wing " + wing_name + (o.plant.empty() ? ", shipped plant" : ", plant file " + o.plant) +
            "; heave demo: the rig is in-process, no LCM");
  std::FILE* info = o.json ? stderr : stdout;
  std::fprintf(info,
               "heave demo: %s wing (plant %s) from a %s, %d flaps, seed %llu -> %s\n"
               "  plant + emulated CAN devices + firmware core (RigCore, lockstep) + learner, one process\n",
               wing_name.c_str(), o.plant.empty() ? "shipped" : o.plant.c_str(), start_name.c_str(), o.flaps,
               static_cast<unsigned long long>(o.seed), out.c_str());
  if (priors.model)
    std::fprintf(info, "  prior %s: model optimum %.4f (model's start %.4f), %d + %d evaluations in %.1f s\n",
                 o.prior.c_str(), priors.model->reward, priors.model->start_reward, priors.model->optimiser_evaluations,
                 priors.model->difference_evaluations, priors.model_solve_s);
  session::ProgressPrinter printer(stderr, session::is_terminal(stderr), 100, false);
  simrig::SessionRigOptions ro;
  ro.wing = wing;
  ro.plant = plant;
  ro.seed = o.seed;
  ro.noise_level = o.noise;
  simrig::SessionRig rig(ro);
  std::optional<bench::OptimumTracker> tracker;
  if (priors.truth) tracker.emplace(plant, cfg.policy, priors.truth->reward, &printer);
  session::Session s(cfg, dir.get(), rig, tracker ? static_cast<session::SessionObserver*>(&*tracker) : &printer);
  if (tracker) tracker->attach(s);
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
      po.references = {{start_name + " (start), noise-free", r0},
                       {"final mean, noise-free", rf},
                       {"triangle, noise-free", bench::noise_free_reward(plant, tri)}};
      pngs = session::plot_runs({dir->path()}, dir->path(), po);
    } catch (const session::PlotError& e) {
      plot_error = e.what();
    }
  }
  const bool ok = in_time && s.phase() == session::Session::Phase::Done;
  if (tracker) write_trace(*tracker, dir->path() / kTraceFile);
  if (ok) dir->mark_finished({s.outcome(), s.progress().flaps});  // as heave learn's (docs/design.md §6.3)
  if (o.json) {
    std::printf(
        "{\"wing\": \"%s\", \"start\": \"%s\", \"baseline\": \"%s\", \"sigma\": %g, \"max_step\": %g, "
        "\"seed\": %llu, "
        "\"flaps\": %lld, \"trials\": %lld, "
        "\"ok\": %s, \"outcome\": \"%s\", \"initial_reward\": %.9g, \"final_reward\": %.9g, "
        "\"final_knots\": [%s], \"distance_to_triangle\": %.6g, \"distance_from_start\": %.6g, "
        "\"start_distance_to_triangle\": %.6g, \"sim_time_s\": %.3f, \"wall_time_s\": %.3f, \"run_dir\": \"%s\", "
        "\"priming_flaps\": %lld%s}\n",
        wing_name.c_str(), start_name.c_str(), o.baseline.c_str(), o.sigma, o.max_step,
        static_cast<unsigned long long>(o.seed), static_cast<long long>(s.progress().flaps),
        static_cast<long long>(s.progress().trials), ok ? "true" : "false", s.outcome().c_str(), r0, rf,
        knots_text(wf, ", ").c_str(), d_tri, d_start, d0_tri, rig.sim_time_s(), wall_s, dir->path().c_str(),
        static_cast<long long>(s.progress().priming_flaps), optimum_json(o, priors, tracker).c_str());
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
        static_cast<long long>(s.progress().priming_flaps), r0, start_name.c_str(), rf, 100.0 * (rf - r0) / r0,
        knots_text(wf, " ").c_str(), d_tri, d0_tri, d_start, dir->path().c_str());
    std::printf("%s", optimum_text(priors, tracker).c_str());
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
  cmd->add_option("--max-step", o->max_step,
                  "step cap: one update moves the mean at most this many perturbations (learner.max_step); 0 = "
                  "none, eq. 4.1 as written")
      ->capture_default_str();
  cmd->add_option("--prior", o->prior,
                  "a model's plant file (heave sysid's fitted plant): start from its optimum, reshape from its "
                  "gradient and curvature (docs/design.md §6.5); the run's plant stays --plant / --wing");
  cmd->add_option("--prior-trials", o->prior_trials,
                  "n0: the model's gradient weighs 1/(1 + n/n0) against the learner's own after n trials")
      ->capture_default_str();
  cmd->add_flag("--track-optimum", o->track_optimum,
                "solve the plant's noise-free optimum and report the flaps until the mean reached 95 % of it "
                "(optimum_trace.csv; implied by --prior)");
  cmd->add_flag("--json", o->json, "print the summary as one JSON object");
  cmd->add_flag("--no-plot", o->no_plot, "skip the PNGs");
  cmd->callback([o, &exit_code] { run_demo(*o, exit_code); });
}

}  // namespace heave::cli
