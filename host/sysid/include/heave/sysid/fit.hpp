// The fit (docs/sysid.md §3): Ceres' Levenberg-Marquardt over the parameters of model.hpp, each
// scaled by its START value, inside its physical bounds; residuals = measured minus predicted,
// divided by each signal's robust noise scale, under a Huber loss on each residual; derivatives by central
// differences of whole segment simulations (the plant has no analytic Jacobian). The wing speed
// while the plate rests (the spin-down) has a noise scale of its own, and the first pass starts
// twice — from START, and with the spin-down's parameters held in a first solve — keeping the
// lower robust cost (docs/sysid.md §1, §3).
//
// Standard errors come from ceres::Covariance, each signal's residuals (the force, the wing speed)
// weighted by their variance and by their own integrated autocorrelation time (turbulence makes
// neighbouring samples far from independent, and over longer in the wing speed than in the force).
// A parameter is not identifiable — reported so, and kept at its START value — when
//  - its conditional standard error (every other parameter held) exceeds max_conditional_rel_se
//    of its value: the data barely feel it;
//  - it carries the weakest direction of a rank-deficient covariance; or
//  - its standard error exceeds max_relative_se of its value; or
//  - its estimate lies on a physical bound.
// Each such parameter is dropped one at a time and the rest fitted again.
// Pairs with |correlation| > correlation_warning are warned about.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "heave/sim/plant.hpp"
#include "heave/sysid/log_data.hpp"
#include "heave/sysid/model.hpp"

namespace heave::sysid {

struct FitOptions {
  std::vector<Param> params = {Param::BaseDrag,       Param::SeparatedLift, Param::SeparatedDrag, Param::AddedMass,
                               Param::BearingViscous, Param::SlipRing,      Param::WakeDecay,     Param::SpinDown};
  int max_iterations = 60;               // per solve: enough to converge (docs/sysid.md §6)
  double huber_delta = 2.0;              // in units of each signal's noise scale
  bool weigh_coast = true;               // the coasting wing's speed by its own noise scale (docs/sysid.md §1)
  double max_conditional_rel_se = 0.05;  // sensitivity threshold (relative standard error, others held)
  double max_relative_se = 0.5;          // beyond: 2 standard errors exceed the value itself
  double correlation_warning = 0.9;
  double relative_step = 1e-2;  // central differences (the wake's bins make finer steps rough)
  int threads = 2;              // segments, and a segment's Jacobian columns, evaluated in parallel
  bool progress = false;        // Ceres' per-iteration lines on stdout
  // The turbulence as a process (docs/sysid.md §1, §3): after the first pass the model flies with a
  // Kalman filter's estimate of START's turbulence, and the fit is polished derivative-free (BOBYQA,
  // polish_evaluations model runs within [1/polish_span, polish_span] x START) before the last solves.
  // Ignored when START has no turbulence (`heave sysid --gust-filter` refuses such a START).
  bool gust_filter = false;
  int polish_evaluations = 400;
  double polish_span = 8.0;
};

struct Estimate {
  Param param;
  double start = 0.0, value = 0.0, se = 0.0;  // se: NaN when not identifiable
  bool identifiable = true;
  std::string reason;  // why not
  // With a bootstrap (bootstrap.hpp) `se` is the bootstrap's; these keep the output-error fit's
  // and give the replicas' mean − value. NaN without one.
  double output_error_se = std::numeric_limits<double>::quiet_NaN();
  double bootstrap_bias = std::numeric_limits<double>::quiet_NaN();
};

struct Correlation {
  Param a, b;
  double r = 0.0;
};

struct FitResult {
  sim::PlantConfig fitted;              // START with the identifiable estimates and the noise level
  std::vector<Estimate> estimates;      // in FitOptions::params' order
  std::vector<Correlation> correlated;  // |r| > correlation_warning
  // The estimates' covariance in plant-file units, indexed as `estimates`: the standard errors'
  // (se_i = sqrt(covariance(i, i))); rows and columns of a parameter kept at START are 0.
  Eigen::MatrixXd covariance;
  // The load-cell noise (rms at the log's noise level) from the force residual's tick-to-tick
  // differences while the plate is at rest; not identifiable without kMinRestTicks of rest.
  double noise_N = 0.0, noise_se_N = 0.0;
  bool noise_identifiable = false;
  int rest_ticks = 0;
  double force_scale_N = 0.0, rate_scale_radps = 0.0;  // robust residual scales at the end
  double coast_scale_radps = 0.0;                      // the wing speed's while the plate is at rest
  double start_rms_force_N = 0.0, rms_force_N = 0.0, start_rms_rate_radps = 0.0, rms_rate_radps = 0.0;
  // The first pass' two starts (docs/sysid.md §3): their robust costs under common scales, and the one kept.
  std::array<double, 2> start_costs{};
  int start_kept = 0;
  // Integrated autocorrelation times of the force's and the wing speed's residuals [residual samples].
  double autocorrelation_force = 1.0, autocorrelation_rate = 1.0;
  int residuals = 0, iterations = 0;
  double seconds = 0.0;
  int bootstrap_replicas = 0;  // 0: the standard errors are the output-error fit's
  // With FitOptions::gust_filter (and turbulence in START): the polish' robust cost before and
  // after, under the scales it began with, and why it stopped.
  bool gust_filter = false;
  double polish_cost_before = 0.0, polish_cost_after = 0.0;
  int polish_evaluations = 0;
  std::string polish_stop;
  std::vector<Param> not_identifiable() const;
};

inline constexpr int kMinRestTicks = 500;

FitResult fit(const sim::PlantConfig& start, const LogData& data, const FitOptions& options = {});

}  // namespace heave::sysid
