// Barycentric interpolation over a regular grid (Munos & Moore's simplex interpolation, as the
// thesis' cart-pole policy, §4.3.1.2): each hypercube cell is split into d! simplices; a point is
// the weighted sum of the d + 1 corners of its simplex (the fractional coordinates sorted
// descending walk from the cell's lower corner to its upper one), so a value costs d + 1 lookups,
// not 2^d. Axes are clamped to their range, or wrap when periodic (an angle).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace heave::cartpole {

struct GridAxis {
  double min = 0.0, max = 1.0;
  int nodes = 2;  // ≥ 2 (periodic: the nodes cover [min, max), max ≡ min)
  bool periodic = false;
};

class BarycentricGrid {
 public:
  // Throws std::invalid_argument for no axes, an axis with fewer than 2 nodes or max ≤ min.
  explicit BarycentricGrid(std::vector<GridAxis> axes);

  std::size_t size() const noexcept { return size_; }  // number of nodes = parameters
  std::size_t dims() const noexcept { return axes_.size(); }
  // The interpolated value of `values` (one per node) at `point` (dims() coordinates).
  double value(const Eigen::VectorXd& values, const double* point) const noexcept;
  // The nodes and weights of `point` (dims() + 1 of each; weights ≥ 0, summing to 1).
  void weights(const double* point, std::vector<std::size_t>& nodes, std::vector<double>& w) const;

 private:
  std::vector<GridAxis> axes_;
  std::vector<std::size_t> stride_;
  std::size_t size_ = 1;
};

}  // namespace heave::cartpole
