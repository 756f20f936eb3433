// NLopt's derivative-free local optimisers (BOBYQA, Sbplx, COBYLA) as peers, one noisy flap per
// objective evaluation: NLopt's callback API drives the rig, so the objective runs the flap
// synchronously and returns its reward (maximised). When NLopt stops before the flap budget is
// spent (its trust region or simplex collapsed on noise, or a roundoff stop), it restarts from
// its best point with the initial step, as a user would; every evaluation of every restart counts.
// The policy it would hand over at any moment is its best point so far (the incumbent NLopt itself
// returns), judged by the noisy rewards it saw.
#pragma once

#include <functional>
#include <string>

#include "heave/learning/peers/optimizer.hpp"

namespace heave::learning::peers {

enum class NloptPeer { Bobyqa, Sbplx, Cobyla };
std::string_view to_string(NloptPeer p);

struct NloptPeerConfig {
  NloptPeer algorithm = NloptPeer::Bobyqa;
  double initial_step = 0.1;  // per parameter (trust-region radius / simplex size)
  long budget = 1000;         // flaps, over all restarts
};

// Called after every flap with the flap count so far and the incumbent (the would-be policy).
using FlapFunction = std::function<double(const Eigen::VectorXd& x)>;
using IncumbentObserver = std::function<void(long flaps, const Eigen::VectorXd& incumbent)>;

struct NloptPeerResult {
  Eigen::VectorXd incumbent;
  double incumbent_reward = 0.0;  // the noisy reward it was chosen on
  long flaps = 0;
  int restarts = 0;
};

// Throws std::invalid_argument on a bad config (sizes, non-positive step or budget).
NloptPeerResult run_nlopt_peer(const Eigen::VectorXd& x0, const Box& box, const NloptPeerConfig& config,
                               const FlapFunction& flap, const IncumbentObserver& observer);

}  // namespace heave::learning::peers
