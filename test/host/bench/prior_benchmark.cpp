// The learning-from-the-model benchmark (docs/benchmarks.md "Learning from the model"); run by hand,
// one perturbed plant per process (set_task_plant holds for the process):
//   build/ci/test/host/bench/prior_benchmark PLANT_SEED SEEDS BUDGET [CURVES_STEM] [--excite-flaps N]
//                                            [--prior-only]
// The "true" plant is the rigid plant with every parameter heave sysid fits, and the load cell's
// noise, times (1 ± u), u uniform in [0.2, 0.5], the sign random too: the recovery test's recipe
// and seeds (test/host/sysid/perturbed_plant.hpp). On it every peer of the harness
// (bench::run_one, base settings, from the thesis' start) and the learner with a prior
// (Session::learner_config of a config with the prior applied, as heave learn --prior runs it)
// spend BUDGET noisy flaps each; the flaps to 95 % of the plant's own optimum are read from the
// same TraceRecorder every EVERY flaps. Three models: the fit of `heave excite`'s run on the true
// plant by `heave sysid` (the same library calls: excite_in_process at noise level 1, load_runs,
// fit from the shipped rigid.toml), one excitation and fit per seed, its flaps counted in; the
// true plant itself (a perfect fit: a bound); and the shipped rigid.toml (no fit at all).
// CURVES_STEM.dat/.gp/.png: the median curves (gnuplot).
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "heave/bench/learn.hpp"
#include "heave/bench/model_prior.hpp"
#include "heave/session/session.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/sysid/excite.hpp"
#include "heave/sysid/fit.hpp"
#include "heave/sysid/log_data.hpp"
#include "heave/sysid/model.hpp"

#include "perturbed_plant.hpp"

namespace {

using namespace heave;
constexpr long kEvery = 5;

// heave excite (in-process, the true plant, noise level 1), then heave sysid from the shipped plant.
sim::PlantConfig fitted_model(const sim::PlantConfig& truth, std::uint64_t seed, int flaps, long* excitation_flaps) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("heave_prior_benchmark_" + std::to_string(::getpid()) + "_" + std::to_string(seed));
  fs::remove_all(dir);
  sysid::ExciteOptions eo;
  eo.seed = seed;
  eo.flaps = flaps;
  const sysid::ExciteResult ex = sysid::excite_in_process(truth, dir, eo);
  if (!ex.ok) {
    std::fprintf(stderr, "prior_benchmark: the excitation failed: %s\n", ex.outcome.c_str());
    std::exit(1);
  }
  const sysid::LogData data = sysid::load_runs({dir});
  fs::remove_all(dir);
  const sysid::FitResult r = sysid::fit(sim::shipped_plant(sim::Wing::Rigid), data);
  std::fprintf(stderr, "heave sysid (excitation seed %llu): %zu of %zu parameters identified, %.1f s\n",
               static_cast<unsigned long long>(seed), r.estimates.size() - r.not_identifiable().size(),
               r.estimates.size(), r.seconds);
  *excitation_flaps = eo.flaps + eo.priming_flaps;
  return r.fitted;
}

// The learner as heave learn --prior builds it, on the harness's task (one noisy flap per trial).
using Trace = std::vector<bench::TraceRecorder::Point>;

Trace prior_run(const sim::PlantConfig& model, std::uint64_t seed, long budget, double optimum,
                double* start_fraction) {
  session::LearnConfig cfg;
  const bench::TaskSpec spec = bench::task_spec(bench::TaskKind::Rigid);
  for (std::size_t i = 0; i < Waveform::kNumParams; ++i) cfg.policy.start[i] = spec.x0[static_cast<Eigen::Index>(i)];
  bench::apply_prior(cfg, bench::solve_model_prior(model, cfg), "model");
  auto wc = session::Session::learner_config(cfg);
  wc.seed = seed;
  learning::WeightPerturbation wp(wc);
  wp.set_feasible([&](const Eigen::VectorXd& w) {
    return Waveform(Waveform::to_params(std::span<const double>(w.data(), 5)), cfg.policy.period_s,
                    cfg.policy.amplitude_m)
        .validate(cfg.policy.limits)
        .empty();
  });
  bench::FlapTask task(bench::TaskKind::Rigid, seed);
  bench::TraceRecorder trace(task, kEvery, optimum);
  trace.record(0, wp.mean());
  *start_fraction = trace.points().front().fraction;
  for (long f = 1; f <= budget; ++f) {
    const learning::Ask a = wp.ask();
    wp.tell(a, task.flap(a.policy));
    trace.record(f, wp.mean());
  }
  trace.finish(budget, wp.mean());
  return trace.points();
}

double median(std::vector<long> v, long budget) {
  for (long& x : v)
    if (x < 0) x = budget + 1;  // never: above every run that got there
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? double(v[v.size() / 2]) : 0.5 * double(v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// One row of the table and one curve: an algorithm's runs (one trace per seed), `offset` flaps spent
// before each run (the excitation: added to its flaps to 95 % and shifted into its curve).
struct Row {
  std::string name;
  std::vector<Trace> runs;
  long offset = 0;
};

// Flaps to `fraction` of the optimum per run, the offset added; -1 = never within the budget.
std::vector<long> flaps_to(const Row& row, double fraction) {
  std::vector<long> out;
  for (const Trace& t : row.runs) {
    const long f = t.empty() ? -1 : bench::flaps_to_reach(t, fraction);
    out.push_back(f < 0 ? -1 : f + row.offset);
  }
  return out;
}

void report(const Row& row, long budget) {
  budget += row.offset;
  const auto cell = [&](const std::vector<long>& v) {
    const long reached = std::count_if(v.begin(), v.end(), [](long x) { return x >= 0; });
    const double m = median(v, budget);
    char c[48];
    if (m > double(budget))
      std::snprintf(c, sizeof c, "never (%ld/%zu)", reached, v.size());
    else
      std::snprintf(c, sizeof c, "%.0f (%ld/%zu)", m, reached, v.size());
    return std::string(c);
  };
  const std::vector<long> to95 = flaps_to(row, 0.95);
  std::string runs;
  for (long x : to95) runs += (runs.empty() ? "" : " ") + (x < 0 ? std::string("-") : std::to_string(x));
  std::printf("| %s | %s | %s | %s |\n", row.name.c_str(), cell(flaps_to(row, 0.90)).c_str(), cell(to95).c_str(),
              runs.c_str());
}

// The median fraction over seeds at each recorded flap, one gnuplot data block per row, and a PNG.
void write_curves(const std::vector<Row>& rows, const std::string& out_stem, std::uint64_t plant_seed) {
  const std::string dat = out_stem + ".dat", gp = out_stem + ".gp";
  std::FILE* d = std::fopen(dat.c_str(), "w");
  if (!d) {
    std::perror(("fopen " + dat).c_str());
    std::exit(1);
  }
  for (const Row& row : rows) {
    std::fprintf(d, "# %s: flaps (excitation included), median fraction of the optimum\n", row.name.c_str());
    const Trace* any = nullptr;
    for (const Trace& t : row.runs)
      if (!t.empty()) any = &t;
    for (std::size_t i = 0; any && i < any->size(); ++i) {
      std::vector<double> f;
      for (const Trace& t : row.runs)
        if (i < t.size()) f.push_back(t[i].fraction);
      std::sort(f.begin(), f.end());
      const double m = f.size() % 2 ? f[f.size() / 2] : 0.5 * (f[f.size() / 2 - 1] + f[f.size() / 2]);
      std::fprintf(d, "%ld %.5f\n", (*any)[i].flaps + row.offset, m);
    }
    std::fprintf(d, "\n\n");
  }
  std::fclose(d);
  std::FILE* g = std::fopen(gp.c_str(), "w");
  if (!g) {
    std::perror(("fopen " + gp).c_str());
    std::exit(1);
  }
  std::fprintf(g,
               "set terminal pngcairo size 1100,700 noenhanced\nset output '%s.png'\nset key inside right bottom "
               "font ',9'\nset grid\n"
               "set xlabel 'flaps on the true plant (the excitation counted in)'\nset ylabel 'noise-free reward of "
               "the mean policy / optimum'\nset yrange [0.3:1.05]\nset title 'plant seed %llu: median over seeds'\n"
               "plot ",
               out_stem.c_str(), static_cast<unsigned long long>(plant_seed));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const bool prior = rows[i].name.rfind("prior", 0) == 0;
    std::fprintf(g, "%s'%s' index %zu using 1:2 with lines lw %d dt %d title '%s'", i ? ", " : "", dat.c_str(), i,
                 prior ? 3 : 1, prior ? 1 : 2, rows[i].name.c_str());
  }
  std::fprintf(g, ", 0.95 with lines dt 3 lc 'black' title '95 %%'\n");
  std::fclose(g);
  if (std::system(("gnuplot '" + gp + "'").c_str()) != 0) std::fprintf(stderr, "prior_benchmark: gnuplot failed\n");
}

}  // namespace

int main(int argc, char** argv) {
  // Positional PLANT_SEED SEEDS BUDGET [CURVES_STEM]; --excite-flaps N (default 60, the recovery
  // test's); --prior-only (the three prior rows, not the peers).
  std::vector<std::string> pos;
  int excite_flaps = sysid::ExciteOptions{}.flaps;
  bool prior_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--excite-flaps" && i + 1 < argc)
      excite_flaps = std::atoi(argv[++i]);
    else if (a == "--prior-only")
      prior_only = true;
    else
      pos.push_back(a);
  }
  if (pos.size() != 3 && pos.size() != 4) {
    std::fprintf(stderr,
                 "usage: prior_benchmark PLANT_SEED SEEDS BUDGET [CURVES_STEM] [--excite-flaps N] [--prior-only]\n");
    return 2;
  }
  const std::uint64_t plant_seed = std::strtoull(pos[0].c_str(), nullptr, 10);
  const int seeds = std::atoi(pos[1].c_str());
  const long budget = std::atol(pos[2].c_str());
  const sim::PlantConfig truth = sysid::perturbed_plant(plant_seed);
  bench::set_task_plant(truth);
  const double optimum = bench::noise_free_optimum(bench::TaskKind::Rigid);
  std::printf("plant seed %llu: optimum %.4f (bench::best_noise_free)\n", static_cast<unsigned long long>(plant_seed),
              optimum);
  std::printf(
      "\n| algorithm | flaps to 90 %%: median (reached) | to 95 %%: median (reached) | each run to 95 %% |\n"
      "|---|---|---|---|\n");
  std::vector<Row> rows;
  for (bench::Algo a : bench::all_algorithms()) {
    if (a == bench::Algo::Cmaes || prior_only) continue;  // needs python3-cmaes through heave evaluate: not here
    Row row{std::string(bench::algo_name(a)), {}, 0};
    for (int s = 1; s <= seeds; ++s) {
      bench::RunSpec spec;
      spec.algo = a;
      spec.seed = static_cast<std::uint64_t>(s);
      spec.budget = budget;
      spec.eval_every = kEvery;
      const bench::RunResult r = bench::run_one(spec);
      row.runs.push_back(r.error.empty() ? r.trace : Trace{});
    }
    report(row, budget);
    rows.push_back(std::move(row));
  }
  // Each seed its own excitation (its own noise draws) and fit: the fit's spread is part of the result.
  long excitation = 0;
  Row fitted_row{"", {}, 0};
  std::vector<double> fitted_starts;
  for (int s = 1; s <= seeds; ++s) {
    const sim::PlantConfig fitted =
        fitted_model(truth, plant_seed * 1000 + static_cast<std::uint64_t>(s), excite_flaps, &excitation);
    double start = 0.0;
    fitted_row.runs.push_back(prior_run(fitted, static_cast<std::uint64_t>(s), budget, optimum, &start));
    fitted_starts.push_back(start);
  }
  std::sort(fitted_starts.begin(), fitted_starts.end());
  char range[96];
  std::snprintf(range, sizeof range, " (start %.3f ... %.3f, median %.3f)", fitted_starts.front(), fitted_starts.back(),
                fitted_starts[fitted_starts.size() / 2]);
  fitted_row.name = "prior: fitted by heave sysid, + " + std::to_string(excitation) + " excitation flaps" + range;
  fitted_row.offset = excitation;
  report(fitted_row, budget);
  rows.push_back(std::move(fitted_row));
  for (const auto& [name, model] : {std::pair<std::string, sim::PlantConfig>{"prior: the true plant", truth},
                                    {"prior: shipped rigid.toml", sim::shipped_plant(sim::Wing::Rigid)}}) {
    Row row{name, {}, 0};
    double start = 0.0;
    for (int s = 1; s <= seeds; ++s)
      row.runs.push_back(prior_run(model, static_cast<std::uint64_t>(s), budget, optimum, &start));
    row.name += " (start " + std::to_string(start).substr(0, 5) + ")";
    report(row, budget);
    rows.push_back(std::move(row));
  }
  if (pos.size() == 4) write_curves(rows, pos[3], plant_seed);
  return 0;
}
