// A parametric bootstrap of a fit (docs/sysid.md §3). The output-error standard errors count the
// sensors' noise only: the plant's turbulence (a process noise the noise-free model cannot follow)
// and the fit's other minima are not in them. Each replica runs the logged runs' own configurations
// again in-process on the fitted plant, with fresh turbulence and sensor noise (another rig seed),
// and is fitted from START as the log was. Where the refits land about the fitted plant is then the
// estimates' uncertainty with both in it: the root mean square of (replica − fitted) is the standard
// error, and the replicas' mean − fitted the fit's bias at that plant.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "heave/sysid/fit.hpp"
#include "heave/sysid/log_data.hpp"

namespace heave::sysid {

inline constexpr double kMaxReplayRest_s = 60.0;  // the raw samples a run keeps after its last flap

struct BootstrapOptions {
  int replicas = 8;
  std::uint64_t seed = 1'000'003;  // replica k's rig seed: seed + k (none a run's own)
  std::filesystem::path scratch;   // replicas' run directories are written here and removed
};

struct BootstrapResult {
  int replicas = 0;                             // fitted
  std::vector<std::vector<double>> estimates;   // [replica][FitResult::estimates index], plant units
  std::vector<double> bias, spread, rms_error;  // per estimate: mean − fitted, sample sd, rms of replica − fitted
  Eigen::MatrixXd covariance;                   // mean of (replica − fitted)(replica − fitted)ᵀ
  double seconds = 0.0;
};

// The rest a run logged after its last flap [s]: its raw samples' span less its flaps' periods,
// within [0, kMaxReplayRest_s].
double logged_rest_s(const LogData& run, double period_s);

// Replicas of the runs `run_dirs` (each with its config.toml) on `fitted.fitted`, each fitted from
// `start` with `options`. Throws DataError when a run's config cannot be read or a replica fails.
BootstrapResult bootstrap(const FitResult& fitted, const sim::PlantConfig& start,
                          const std::vector<std::filesystem::path>& run_dirs, const LoadOptions& load,
                          const FitOptions& options, const BootstrapOptions& bootstrap_options);

// The fit's standard errors and covariance replaced by the bootstrap's (each estimate keeps its
// output-error one in Estimate::output_error_se, and gets its bootstrap bias). The correlation
// warnings stay the output-error fit's: a few replicas tell a spread, not a correlation.
void apply_bootstrap(const BootstrapResult& b, FitResult& fit);

}  // namespace heave::sysid
