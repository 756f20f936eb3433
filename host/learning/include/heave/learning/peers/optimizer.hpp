// The shape every peer optimiser of the learning benchmark shares with the project's learner
// (weight_perturbation.hpp): ask() gives the parameters of the next flap, tell() its reward (to
// MAXIMISE), mean() the policy the algorithm would hand over now (its current estimate, not a
// sample). One flap per ask; asks and tells alternate, so every flap an algorithm spends
// (antithetic partners included) is one ask.
//
//   auto opt = make_spsa(x0, box, SpsaConfig{});
//   for (int flap = 0; flap < budget; ++flap) {
//     const Eigen::VectorXd x = opt->ask();
//     opt->tell(x, run_flap(x));
//   }
//   deploy(opt->mean());
//
// NLopt's optimisers are callback-driven, not ask/tell: nlopt_peer.hpp runs them with the flap as
// their objective instead.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace heave::learning::peers {

// Bounds on the parameters (both empty = unbounded; else size N with lower <= upper).
struct Box {
  Eigen::VectorXd lower, upper;
  bool bounded() const { return lower.size() > 0; }
  void project(Eigen::Ref<Eigen::VectorXd> x) const;
  // Throws std::invalid_argument naming `who` when the sizes or the order are wrong.
  void check(Eigen::Index n, const std::string& who) const;
};

class AskTellOptimizer {
 public:
  virtual ~AskTellOptimizer() = default;
  virtual std::string_view name() const = 0;
  // Parameters of the next flap, inside the box. Throws std::logic_error when the previous ask
  // has not been told.
  virtual Eigen::VectorXd ask() = 0;
  // The reward of the last ask (x must be that ask). Throws std::invalid_argument on a
  // non-finite reward, std::logic_error when nothing was asked.
  virtual void tell(const Eigen::VectorXd& x, double reward) = 0;
  virtual const Eigen::VectorXd& mean() const = 0;
  virtual std::uint64_t iterations() const = 0;  // completed updates of the mean
};

// Shared bookkeeping: alternation of ask/tell and the reward check.
class AskTellGuard {
 public:
  void on_ask(std::string_view who);
  void on_tell(std::string_view who, const Eigen::VectorXd& x, const Eigen::VectorXd& asked, double reward);

 private:
  bool outstanding_ = false;
};

}  // namespace heave::learning::peers
