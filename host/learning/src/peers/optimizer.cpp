// Box projection and the ask/tell alternation shared by the peer optimisers.
#include "heave/learning/peers/optimizer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace heave::learning::peers {

void Box::project(Eigen::Ref<Eigen::VectorXd> x) const {
  if (bounded()) x = x.cwiseMax(lower).cwiseMin(upper);
}

void Box::check(Eigen::Index n, const std::string& who) const {
  if (lower.size() == 0 && upper.size() == 0) return;
  if (lower.size() != n || upper.size() != n)
    throw std::invalid_argument(who + ": bounds must both be empty or have the parameters' size " + std::to_string(n));
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(lower[i] <= upper[i]))
      throw std::invalid_argument(who + ": lower bound " + std::to_string(i) + " exceeds the upper bound");
}

void AskTellGuard::on_ask(std::string_view who) {
  if (outstanding_) throw std::logic_error(std::string(who) + ": ask() called again before the previous ask was told");
  outstanding_ = true;
}

void AskTellGuard::on_tell(std::string_view who, const Eigen::VectorXd& x, const Eigen::VectorXd& asked,
                           double reward) {
  if (!outstanding_) throw std::logic_error(std::string(who) + ": tell() without an outstanding ask()");
  if (x.size() != asked.size() || x != asked)
    throw std::invalid_argument(std::string(who) + ": tell() must carry the parameters of the last ask()");
  if (!std::isfinite(reward))
    throw std::invalid_argument(std::string(who) + ": the reward must be finite, got " + std::to_string(reward));
  outstanding_ = false;
}

}  // namespace heave::learning::peers
