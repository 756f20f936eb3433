// NLopt BOBYQA / Sbplx / COBYLA with one noisy flap per evaluation (nlopt_peer.hpp).
#include "heave/learning/peers/nlopt_peer.hpp"

#include <stdexcept>
#include <vector>

#include <nlopt.hpp>

namespace heave::learning::peers {

std::string_view to_string(NloptPeer p) {
  switch (p) {
    case NloptPeer::Bobyqa:
      return "bobyqa";
    case NloptPeer::Sbplx:
      return "sbplx";
    case NloptPeer::Cobyla:
      return "cobyla";
  }
  return "?";
}

namespace {

nlopt::algorithm algorithm_of(NloptPeer p) {
  switch (p) {
    case NloptPeer::Bobyqa:
      return nlopt::LN_BOBYQA;
    case NloptPeer::Sbplx:
      return nlopt::LN_SBPLX;
    case NloptPeer::Cobyla:
      return nlopt::LN_COBYLA;
  }
  return nlopt::LN_BOBYQA;
}

struct Run {
  const FlapFunction* flap;
  const IncumbentObserver* observer;
  NloptPeerResult result;
  bool has_incumbent = false;
};

double objective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto* run = static_cast<Run*>(data);
  const Eigen::VectorXd p = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  const double r = (*run->flap)(p);
  ++run->result.flaps;
  if (!run->has_incumbent || r > run->result.incumbent_reward) {
    run->result.incumbent = p;
    run->result.incumbent_reward = r;
    run->has_incumbent = true;
  }
  if (*run->observer) (*run->observer)(run->result.flaps, run->result.incumbent);
  return r;
}

}  // namespace

NloptPeerResult run_nlopt_peer(const Eigen::VectorXd& x0, const Box& box, const NloptPeerConfig& config,
                               const FlapFunction& flap, const IncumbentObserver& observer) {
  const std::string who = std::string("nlopt-") + std::string(to_string(config.algorithm));
  if (x0.size() == 0) throw std::invalid_argument(who + ": the start point is empty");
  if (!(config.initial_step > 0.0) || config.budget < 1)
    throw std::invalid_argument(who + ": need initial_step > 0 and a budget of at least one flap");
  if (!flap) throw std::invalid_argument(who + ": no flap function");
  box.check(x0.size(), who);
  if (config.algorithm == NloptPeer::Bobyqa && !box.bounded())
    throw std::invalid_argument(who + ": BOBYQA needs bounds");
  Run run{&flap, &observer, {}, false};
  Eigen::VectorXd start = x0;
  box.project(start);
  const auto n = static_cast<unsigned>(x0.size());
  while (run.result.flaps < config.budget) {
    nlopt::opt opt(algorithm_of(config.algorithm), n);
    opt.set_max_objective(objective, &run);
    if (box.bounded()) {
      opt.set_lower_bounds(std::vector<double>(box.lower.data(), box.lower.data() + n));
      opt.set_upper_bounds(std::vector<double>(box.upper.data(), box.upper.data() + n));
    }
    opt.set_initial_step(config.initial_step);
    opt.set_maxeval(static_cast<int>(config.budget - run.result.flaps));
    std::vector<double> x(start.data(), start.data() + n);
    double f = 0.0;
    const long before = run.result.flaps;
    try {
      opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited&) {
      // Noise makes the model's predicted decrease unreachable: a normal stop here.
    } catch (const std::runtime_error&) {
      // NLOPT_FAILURE (e.g. a degenerate simplex on noise): restart like any other stop.
    }
    if (run.result.flaps == before) break;  // NLopt refused to evaluate anything: do not spin
    start = run.result.incumbent;
    if (run.result.flaps < config.budget) ++run.result.restarts;
  }
  return run.result;
}

}  // namespace heave::learning::peers
