// The fit's cost function (segment_cost.hpp).
#include "heave/sysid/segment_cost.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <thread>

namespace heave::sysid {

double robust(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? r : std::copysign(std::sqrt(2.0 * delta * a - delta * delta), r);
}

double huber_rho(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? r * r : 2.0 * delta * a - delta * delta;
}

sim::PlantConfig Setup::config(const double* const* x) const {
  sim::PlantConfig c = start;
  for (int k = 0; k < kNumParams; ++k) set(c, static_cast<Param>(k), x[k][0] * scale[static_cast<std::size_t>(k)]);
  return c;
}

SegmentCost::SegmentCost(const SegmentModel& model, const Setup& setup) : model_(model), setup_(setup) {
  set_num_residuals(model.force_residuals() + model.rate_residuals());
  for (int k = 0; k < kNumParams; ++k) mutable_parameter_block_sizes()->push_back(1);
}

bool SegmentCost::Evaluate(const double* const* x, double* residuals, double** jacobians) const {
  for (int k = 0; k < kNumParams; ++k)
    if (!std::isfinite(x[k][0])) return false;
  if (!eval(x, residuals)) return false;  // the model diverged: Ceres shrinks its step
  if (!jacobians) return true;
  std::vector<int> columns;
  for (int k = 0; k < kNumParams; ++k)
    if (jacobians[k]) columns.push_back(k);
  // A column is two simulations of the whole segment: the columns are split over the threads.
  const int threads = std::clamp(setup_.threads, 1, std::max(1, static_cast<int>(columns.size())));
  std::vector<char> ok(static_cast<std::size_t>(threads), 1);
  const auto work = [&](int t) {
    for (std::size_t c = static_cast<std::size_t>(t); c < columns.size(); c += static_cast<std::size_t>(threads))
      if (!difference(x, columns[c], jacobians[columns[c]])) ok[static_cast<std::size_t>(t)] = 0;
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();
  return std::all_of(ok.begin(), ok.end(), [](char v) { return v != 0; });
}

bool SegmentCost::difference(const double* const* x, int k, double* column) const {
  const int n = num_residuals();
  std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
  std::array<double, kNumParams> xs{};
  std::array<const double*, kNumParams> ptr{};
  for (int j = 0; j < kNumParams; ++j) {
    xs[static_cast<std::size_t>(j)] = x[j][0];
    ptr[static_cast<std::size_t>(j)] = &xs[static_cast<std::size_t>(j)];
  }
  const auto u = static_cast<std::size_t>(k);
  const double h = setup_.step * std::max(std::abs(x[k][0]), 1e-2);
  xs[u] = x[k][0] + h;
  if (!eval(ptr.data(), hi.data())) return false;
  xs[u] = x[k][0] - h;
  if (!eval(ptr.data(), lo.data())) return false;
  for (int i = 0; i < n; ++i)
    column[i] = (hi[static_cast<std::size_t>(i)] - lo[static_cast<std::size_t>(i)]) / (2.0 * h);
  return true;
}

bool SegmentCost::eval(const double* const* x, double* out) const {
  if (!model_.residuals(setup_.config(x), out, setup_.gust_filter)) return false;
  const int nf = model_.force_residuals(), n = num_residuals();
  const double d = setup_.huber_delta;
  const Scales& s = *setup_.scales;
  for (int i = 0; i < nf; ++i) out[i] = robust(out[i] / s.force, d);
  const std::vector<char>& coast = model_.rate_at_rest();
  for (int i = nf; i < n; ++i)
    out[i] = robust(out[i] / (coast[static_cast<std::size_t>(i - nf)] ? s.coast : s.rate), d);
  return true;
}

}  // namespace heave::sysid
