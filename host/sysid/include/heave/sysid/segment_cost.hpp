// The fit's cost function (fit.cpp, docs/sysid.md §1, §3): one segment's residuals, each divided by
// its signal's noise scale and robustified, with central-difference derivatives of the model.
#pragma once

#include <array>
#include <vector>

#include <ceres/ceres.h>

#include "heave/sim/plant.hpp"
#include "heave/sysid/model.hpp"

namespace heave::sysid {

// The Huber loss of one residual (in noise-scale units) as a residual: its square is Huber's
// ρ(r) — r² inside ±delta, 2·delta·|r| − delta² beyond. A ceres::LossFunction would apply to a
// whole residual block, and a block here is a whole segment of thousands of residuals (its
// simulation yields them all at once), so the loss is applied to each residual before Ceres sees it.
double robust(double r, double delta);
// Huber's ρ(r) itself: robust(r, delta)², the cost one residual adds.
double huber_rho(double r, double delta);

// Each signal's robust scale; the cost functions divide by it.
struct Scales {
  double force = 1.0, rate = 1.0, coast = 1.0;  // coast: the wing speed while the plate is at rest
};

struct Setup {
  sim::PlantConfig start;
  std::array<double, kNumParams> scale{};  // x = value / scale
  const Scales* scales = nullptr;
  double step = 1e-3;  // of a central difference, relative to x
  double huber_delta = 2.0;
  int threads = 1;           // for a Jacobian's columns
  bool gust_filter = false;  // the model's turbulence filter (SegmentModel::residuals)
  sim::PlantConfig config(const double* const* x) const;
};

// One segment's residuals, all kNumParams parameters as blocks of size 1 (constant ones are held
// by the problem, and Ceres asks no Jacobian for them).
class SegmentCost final : public ceres::CostFunction {
 public:
  SegmentCost(const SegmentModel& model, const Setup& setup);
  bool Evaluate(const double* const* x, double* residuals, double** jacobians) const override;
  // The scaled, robustified residuals at x; false when the model diverges there.
  bool eval(const double* const* x, double* out) const;

 private:
  // Column k of the Jacobian by central differences; false when the model diverges.
  bool difference(const double* const* x, int k, double* column) const;

  const SegmentModel& model_;
  const Setup& setup_;
};

}  // namespace heave::sysid
