// The parametric bootstrap of a fit (bootstrap.hpp, docs/sysid.md §3).
#include "heave/sysid/bootstrap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "heave/common/rig_spec.hpp"
#include "heave/session/config.hpp"
#include "heave/sysid/excite.hpp"

namespace heave::sysid {
namespace {

namespace fs = std::filesystem;

struct LoggedRun {
  session::LearnConfig config;
  double rest_s = 0.0;
};

LoggedRun read_run(const fs::path& dir, const LoadOptions& load) {
  LoggedRun r;
  try {
    r.config = session::load_config((dir / "config.toml").string());
  } catch (const heave::Error& e) {
    throw DataError(dir.string() + ": the bootstrap runs the run's config again, and it cannot be read: " + e.what());
  }
  r.rest_s = logged_rest_s(load_runs({dir}, load), r.config.policy.period_s);
  return r;
}

// One replica: every run again on the fitted plant, then the fit from START.
std::vector<double> replica(const FitResult& fitted, const sim::PlantConfig& start, const std::vector<LoggedRun>& runs,
                            const FitOptions& options, const BootstrapOptions& b, int k) {
  std::vector<fs::path> dirs;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const fs::path out = b.scratch / ("replica_" + std::to_string(k) + "_run_" + std::to_string(i));
    fs::remove_all(out);
    const std::uint64_t seed = b.seed + static_cast<std::uint64_t>(k) * runs.size() + i;
    const ExciteResult r = replay_in_process(runs[i].config, fitted.fitted, out, seed, runs[i].rest_s);
    if (!r.ok)
      throw DataError("bootstrap replica " + std::to_string(k) + ": the run on the fitted plant failed: " + r.outcome);
    dirs.push_back(out);
  }
  LoadOptions replay_load;
  replay_load.simulated_plant = true;  // the in-process rig steps one tick per tick
  const LogData data = load_runs(dirs, replay_load);
  for (const fs::path& d : dirs) fs::remove_all(d);
  FitOptions o = options;
  o.progress = false;
  const FitResult r = fit(start, data, o);
  std::vector<double> v;
  for (const Estimate& e : r.estimates) v.push_back(e.value);
  return v;
}

}  // namespace

double logged_rest_s(const LogData& run, double period_s) {
  const double logged_s = static_cast<double>(run.samples + run.dropped_samples) * rig_spec::kTick_s;
  return std::clamp(logged_s - static_cast<double>(run.trials) * period_s, 0.0, kMaxReplayRest_s);
}

BootstrapResult bootstrap(const FitResult& fitted, const sim::PlantConfig& start, const std::vector<fs::path>& run_dirs,
                          const LoadOptions& load, const FitOptions& options, const BootstrapOptions& b) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<LoggedRun> runs;
  for (const fs::path& d : run_dirs) runs.push_back(read_run(d, load));
  fs::create_directories(b.scratch);
  BootstrapResult out;
  for (int k = 0; k < b.replicas; ++k) out.estimates.push_back(replica(fitted, start, runs, options, b, k));
  out.replicas = b.replicas;
  const std::size_t n = fitted.estimates.size();
  out.bias.assign(n, 0.0);
  out.spread.assign(n, 0.0);
  out.rms_error.assign(n, 0.0);
  out.covariance = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  const double m = std::max(1, out.replicas);
  for (const std::vector<double>& v : out.estimates) {
    Eigen::VectorXd d(static_cast<Eigen::Index>(n));
    for (std::size_t j = 0; j < n; ++j) {
      const Estimate& e = fitted.estimates[j];
      d(static_cast<Eigen::Index>(j)) = e.identifiable ? v[j] - e.value : 0.0;
    }
    out.covariance += d * d.transpose() / m;
    for (std::size_t j = 0; j < n; ++j) out.bias[j] += d(static_cast<Eigen::Index>(j)) / m;
  }
  for (std::size_t j = 0; j < n; ++j) {
    const auto u = static_cast<Eigen::Index>(j);
    out.rms_error[j] = std::sqrt(out.covariance(u, u));
    // sd² = (m / (m − 1)) (mean square − bias²)
    const double var = out.covariance(u, u) - out.bias[j] * out.bias[j];
    out.spread[j] = out.replicas > 1 ? std::sqrt(std::max(0.0, var) * m / (m - 1.0)) : 0.0;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void apply_bootstrap(const BootstrapResult& b, FitResult& fit) {
  if (b.replicas < 2 || b.rms_error.size() != fit.estimates.size()) return;
  for (std::size_t j = 0; j < fit.estimates.size(); ++j) {
    Estimate& e = fit.estimates[j];
    if (!e.identifiable) continue;
    e.output_error_se = e.se;
    e.se = b.rms_error[j];
    e.bootstrap_bias = b.bias[j];
  }
  fit.covariance = b.covariance;
  fit.bootstrap_replicas = b.replicas;
}

}  // namespace heave::sysid
