// Augmented random search (Mania, Guy & Recht 2018, "Simple random search provides a competitive
// approach to reinforcement learning"), V1-t, for a reward to maximise. Iteration: draw
// `directions` δ_k ~ N(0, I), spend two flaps on θ ± ν δ_k (antithetic pairs), keep the top b
// directions by max(r₊, r₋), and step
//   θ ← Π(θ + α / (b σ_R) Σ_top (r₊ − r₋) δ_k),  σ_R = std of the 2b rewards kept.
// V2-t differs only by normalising a linear policy's observed states; a flapping waveform has no
// state input (the parameters ARE the policy), so V1-t and V2-t coincide here.
#pragma once

#include <vector>

#include "heave/learning/peers/optimizer.hpp"
#include "heave/learning/random.hpp"

namespace heave::learning::peers {

struct ArsConfig {
  double step = 0.02;   // α
  double noise = 0.05;  // ν, exploration noise per parameter
  int directions = 4;   // N directions per iteration (2N flaps)
  int top = 2;          // b ≤ N directions used in the update
  std::uint64_t seed = 1;
};

class Ars final : public AskTellOptimizer {
 public:
  Ars(const Eigen::VectorXd& x0, Box box, const ArsConfig& config);  // throws std::invalid_argument
  std::string_view name() const override { return "ars"; }
  Eigen::VectorXd ask() override;
  void tell(const Eigen::VectorXd& x, double reward) override;
  const Eigen::VectorXd& mean() const override { return theta_; }
  std::uint64_t iterations() const override { return iterations_; }

 private:
  void draw_directions();
  void update();

  ArsConfig config_;
  Box box_;
  Eigen::VectorXd theta_, asked_;
  Eigen::MatrixXd deltas_;  // one direction per column
  std::vector<double> r_plus_, r_minus_;
  Rng rng_;
  AskTellGuard guard_;
  int next_ = 0;  // flap index within the iteration, 0 .. 2N−1
  std::uint64_t iterations_ = 0;
};

}  // namespace heave::learning::peers
