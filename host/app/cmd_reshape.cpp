// heave reshape: the SNR-maximising per-axis variances (eq. 4.16, NLopt SLSQP) for a gradient.
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "heave/learning/reshape.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

struct ReshapeCliOptions {
  std::string grad;
  double total_variance = 0.0;
  double floor = 0.0;
  std::size_t max_dims = 20;
  bool json = false;
};

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void print(const learning::ReshapeResult& r, bool json) {
  const auto n = r.variances.size();
  if (json) {
    std::printf("{\"variances\": [");
    for (Eigen::Index i = 0; i < n; ++i) std::printf("%s%.17g", i ? ", " : "", r.variances[i]);
    std::printf("], \"sigmas\": [");
    for (Eigen::Index i = 0; i < n; ++i) std::printf("%s%.17g", i ? ", " : "", std::sqrt(r.variances[i]));
    std::printf("], \"snr_before\": %.17g, \"snr_after\": %.17g, \"evaluations\": %d, \"optimised\": %s}\n",
                r.snr_before, r.snr_after, r.evaluations, r.optimised ? "true" : "false");
    return;
  }
  std::printf("axis  sigma          sigma^2\n");
  for (Eigen::Index i = 0; i < n; ++i)
    std::printf("%4ld  %-13.6g  %.6g\n", static_cast<long>(i), std::sqrt(r.variances[i]), r.variances[i]);
  std::printf("snr_before  %.6g   (isotropic, eq. 4.16)\nsnr_after   %.6g\nevaluations %d\n", r.snr_before, r.snr_after,
              r.evaluations);
}

}  // namespace

void add_reshape_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<ReshapeCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("reshape", "SNR-maximising sampling variances for a gradient (thesis eq. 4.16, SLSQP)");
  cmd->add_option("--grad", opt->grad, "gradient estimate g1,..,gN")->required();
  cmd->add_option("--total-variance", opt->total_variance, "C = sum of sigma_i^2 (> 0)")->required();
  cmd->add_option("--floor", opt->floor, "lower bound on each sigma_i^2 (>= 0, N*floor <= C)")->capture_default_str();
  cmd->add_option("--max-dims", opt->max_dims, "optimise only the k largest |g_i|")->capture_default_str();
  cmd->add_flag("--json", opt->json, "machine-readable output");
  cmd->callback([opt, &exit_code] {
    const auto g = parse_list(opt->grad, "--grad");
    if (g.size() < 2) throw UsageError("--grad: got 1 component; reshaping needs N >= 2");
    if (!(opt->total_variance > 0.0))
      throw UsageError("--total-variance: " + std::to_string(opt->total_variance) + " must be > 0");
    if (!(opt->floor >= 0.0)) throw UsageError("--floor: " + std::to_string(opt->floor) + " must be >= 0");
    if (opt->floor * static_cast<double>(g.size()) > opt->total_variance)
      throw UsageError("--floor: N*floor = " + std::to_string(opt->floor * static_cast<double>(g.size())) +
                       " exceeds --total-variance " + std::to_string(opt->total_variance) + " (need floor <= C/N)");
    if (opt->max_dims == 0) throw UsageError("--max-dims: must be >= 1");
    bool any = false;
    for (double x : g) any = any || x != 0.0;
    if (!any) throw UsageError("--grad: all components are zero, so there is no direction to reshape towards");
    learning::ReshapeOptions o;
    o.total_variance = opt->total_variance;
    o.floor_variance = opt->floor;
    o.max_dims = opt->max_dims;
    print(learning::reshape_variances(to_vector(g), o), opt->json);
    exit_code = 0;
  });
}

}  // namespace heave::cli
