// heave sysid: fit the plant's physical parameters to a tank from its runs' 1 kHz raw samples
// (docs/sysid.md). Flags, then heave/sysid's load_runs, fit and outputs.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "heave/sim/plant_file.hpp"
#include "heave/sysid/bootstrap.hpp"
#include "heave/sysid/fit.hpp"
#include "heave/sysid/fit_output.hpp"
#include "heave/sysid/log_data.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

namespace fs = std::filesystem;

struct SysidOptions {
  std::vector<std::string> runs;
  std::string plant, out, plot;
  bool no_plot = false, progress = false, simulated_plant = false, gust_filter = false;
  int bootstrap = 0;  // replicas; 0 = the output-error standard errors
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("--plant: cannot read " + path + " (expected a plant file: sim/plants/rigid.toml)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The parametric bootstrap's standard errors in place of the output-error fit's (bootstrap.hpp).
void bootstrap_errors(const SysidOptions& o, const sim::PlantConfig& start, const sysid::FitOptions& fo,
                      sysid::FitResult& r) {
  std::printf("heave sysid: bootstrap, %d replicas of the runs on the fitted plant, each refitted from %s\n",
              o.bootstrap, o.plant.c_str());
  std::fflush(stdout);
  sysid::BootstrapOptions bo;
  bo.replicas = o.bootstrap;
  bo.scratch = fs::temp_directory_path() / ("heave_sysid_bootstrap_" + std::to_string(::getpid()));
  struct Removed {  // the replicas' directories go however the bootstrap ends
    fs::path dir;
    ~Removed() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } scratch{bo.scratch};
  sysid::BootstrapResult b;
  try {
    b = sysid::bootstrap(r, start, std::vector<fs::path>(o.runs.begin(), o.runs.end()), {o.simulated_plant}, fo, bo);
  } catch (const sysid::DataError& e) {
    throw UsageError(std::string("--bootstrap: ") + e.what());
  }
  sysid::apply_bootstrap(b, r);
  std::printf("heave sysid: bootstrap done in %.1f s\n", b.seconds);
}

void run_sysid(const SysidOptions& o, int& exit_code) {
  if (o.bootstrap == 1)
    throw UsageError(
        "--bootstrap 1: one replica has no spread; give 0 (no bootstrap) or at least 2 (the recovery "
        "test uses 8)");
  const std::string start_text = read_text(o.plant);
  sim::PlantConfig start;
  try {
    start = sim::parse_plant_file(start_text, o.plant);
  } catch (const heave::Error& e) {
    throw UsageError(std::string("--plant: ") + e.what());
  }
  if (o.gust_filter && !(start.turbulence_rel > 0.0))
    throw UsageError("--gust-filter: " + o.plant +
                     " has no turbulence (turbulence.relative_rms = 0); the filter takes its level and correlation "
                     "time from the start plant file: give one with turbulence (sim/plants/rigid.toml has 0.079)");
  sysid::LogData data;
  try {
    data = sysid::load_runs(std::vector<fs::path>(o.runs.begin(), o.runs.end()), {o.simulated_plant});
  } catch (const sysid::DataError& e) {
    throw UsageError(e.what());
  }
  std::printf("heave sysid: %zu segment(s), %.1f s of raw samples, %lld flaps; fitting from %s\n", data.segments.size(),
              static_cast<double>(data.samples) * 1e-3, static_cast<long long>(data.trials), o.plant.c_str());
  if (data.off_time_ticks > 0 && o.simulated_plant)
    std::printf(
        "heave sysid: %lld tick(s) the rig ran late, kept (--simulated-plant: heave-sim steps one tick per SYNC)\n",
        static_cast<long long>(data.off_time_ticks));
  else if (data.off_time_ticks > 0)
    std::printf(
        "heave sysid: %lld tick(s) the rig ran late (rig time off 1 ms by more than %lld us) split the "
        "samples there; %lld samples in stretches under %.0f s left out (a PREEMPT_RT kernel keeps ticks on time)\n",
        static_cast<long long>(data.off_time_ticks), static_cast<long long>(sysid::kMaxTickSlip_us),
        static_cast<long long>(data.dropped_samples), sysid::kMinSegment_s);
  std::fflush(stdout);
  sysid::FitOptions fo;
  fo.progress = o.progress;
  fo.gust_filter = o.gust_filter;
  sysid::FitResult r = sysid::fit(start, data, fo);
  if (o.bootstrap > 0) bootstrap_errors(o, start, fo, r);
  std::printf("%s", sysid::fit_report(r).c_str());
  std::printf("%s", sysid::reward_report(r).c_str());
  if (r.not_identifiable().size() == r.estimates.size())
    throw UsageError(
        "the runs identify none of the parameters (listed above); nothing written: record an "
        "excitation with `heave excite` and fit that");
  const std::string text = sysid::fitted_plant_text(start_text, r);
  {
    std::ofstream out(o.out);
    if (!(out << text)) throw heave::Error("cannot write " + o.out);
  }
  std::printf("heave sysid: wrote %s\n", o.out.c_str());
  if (!o.no_plot) {
    const fs::path png =
        o.plot.empty() ? fs::path(fs::path(o.out).replace_extension("").string() + "_fit.png") : fs::path(o.plot);
    sysid::plot_fit(r.fitted, data, png, 10.0, 4.0, r.gust_filter);  // OutputError: gnuplot failed (exit 1)
    std::printf("heave sysid: wrote %s\n", png.c_str());
  }
  exit_code = heave::exit_code::kSuccess;
}

}  // namespace

void add_sysid_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SysidOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sysid", "Fit the plant's physical parameters to a tank from runs' raw samples (Ceres; docs/sysid.md)");
  cmd->add_option("runs", o->runs, "run directories with raw samples (heave excite, heave learn with --raw)")
      ->required();
  cmd->add_option("--plant", o->plant, "the start plant file (e.g. sim/plants/rigid.toml)")->required();
  cmd->add_option("--out", o->out, "the fitted plant file to write (heave-sim, heave demo --plant read it)")
      ->required();
  cmd->add_option("--plot", o->plot, "PNG of measured vs predicted force and wing speed (default: OUT_fit.png)");
  cmd->add_flag("--no-plot", o->no_plot, "no PNG");
  cmd->add_flag("--progress", o->progress, "Ceres' iterations on stdout");
  cmd->add_option("--bootstrap", o->bootstrap,
                  "standard errors from N replicas of the runs on the fitted plant, each refitted (turbulence and "
                  "the fit's other minima in them; about N fits' time; docs/sysid.md §3)")
      ->check(CLI::Range(0, 1000));
  cmd->add_flag("--gust-filter", o->gust_filter,
                "after the first pass, fly the model with a Kalman filter's estimate of the plant file's turbulence "
                "and polish the fit derivative-free (removes the turbulence's bias when START is near; "
                "docs/sysid.md §3)");
  cmd->add_flag("--simulated-plant", o->simulated_plant,
                "the runs drove heave-sim, whose plant steps one tick per SYNC: a tick the rig ran late is "
                "kept, not split at (docs/sysid.md §2)");
  cmd->callback([o, &exit_code] { run_sysid(*o, exit_code); });
}

}  // namespace heave::cli
