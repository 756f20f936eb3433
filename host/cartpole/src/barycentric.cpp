// Barycentric (simplex) interpolation on a grid (barycentric.hpp).
#include "heave/cartpole/barycentric.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace heave::cartpole {

namespace {
constexpr std::size_t kMaxDims = 8;  // the stack arrays below
}

BarycentricGrid::BarycentricGrid(std::vector<GridAxis> axes) : axes_(std::move(axes)) {
  if (axes_.empty() || axes_.size() > kMaxDims)
    throw std::invalid_argument("barycentric grid: " + std::to_string(axes_.size()) + " axes (expected 1 .. 8)");
  for (std::size_t i = 0; i < axes_.size(); ++i) {
    if (axes_[i].nodes < 2)
      throw std::invalid_argument("barycentric grid: axis " + std::to_string(i) + " has " +
                                  std::to_string(axes_[i].nodes) + " nodes (expected at least 2)");
    if (!(axes_[i].max > axes_[i].min))
      throw std::invalid_argument("barycentric grid: axis " + std::to_string(i) + " needs max > min");
    stride_.push_back(size_);
    size_ *= static_cast<std::size_t>(axes_[i].nodes);
  }
}

void BarycentricGrid::weights(const double* point, std::vector<std::size_t>& nodes, std::vector<double>& w) const {
  const std::size_t d = axes_.size();
  std::array<std::size_t, kMaxDims> base{}, order{};
  std::array<double, kMaxDims> frac{};
  for (std::size_t i = 0; i < d; ++i) {
    const GridAxis& a = axes_[i];
    const double span = a.max - a.min;
    double u;
    if (a.periodic) {
      u = (point[i] - a.min) / span * a.nodes;
      u = std::fmod(u, double(a.nodes));
      if (u < 0.0) u += a.nodes;
      base[i] = std::min(static_cast<std::size_t>(u), static_cast<std::size_t>(a.nodes - 1));
    } else {
      u = std::clamp((point[i] - a.min) / span * (a.nodes - 1), 0.0, double(a.nodes - 1));
      base[i] = std::min(static_cast<std::size_t>(u), static_cast<std::size_t>(a.nodes - 2));
    }
    frac[i] = std::clamp(u - double(base[i]), 0.0, 1.0);
  }
  std::iota(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(d), 0);
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(d),
            [&](std::size_t a, std::size_t b) { return frac[a] > frac[b]; });
  nodes.assign(d + 1, 0);
  w.assign(d + 1, 0.0);
  std::array<std::size_t, kMaxDims> idx = base;
  const auto flat = [&] {
    std::size_t f = 0;
    for (std::size_t i = 0; i < d; ++i) f += idx[i] * stride_[i];
    return f;
  };
  nodes[0] = flat();
  w[0] = 1.0 - frac[order[0]];
  for (std::size_t k = 0; k < d; ++k) {
    const std::size_t axis = order[k];
    idx[axis] = (idx[axis] + 1) % static_cast<std::size_t>(axes_[axis].nodes);  // wraps only when periodic
    nodes[k + 1] = flat();
    w[k + 1] = frac[axis] - (k + 1 < d ? frac[order[k + 1]] : 0.0);
  }
}

double BarycentricGrid::value(const Eigen::VectorXd& values, const double* point) const noexcept {
  thread_local std::vector<std::size_t> nodes;
  thread_local std::vector<double> w;
  weights(point, nodes, w);
  double v = 0.0;
  for (std::size_t k = 0; k < nodes.size(); ++k) v += w[k] * values[static_cast<Eigen::Index>(nodes[k])];
  return v;
}

}  // namespace heave::cartpole
