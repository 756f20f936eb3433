// The evaluation interface of `heave evaluate` (protocol in docs/benchmarks.md): JSON lines, one
// request per line in, one response per line out, so any optimiser in any language can drive the
// simulated rig ask/tell style: it sends parameters, it gets the reward of one (or N) noisy flaps.
//
//   {"op":"info"}                       -> {"ok":true,"task":"rigid","dim":5,"x0":[..],"lower":[..],
//                                           "upper":[..],"budget":1000,"flaps_used":0,"maximise":true}
//   {"op":"flap","x":[..5..]}           -> {"ok":true,"reward":r,"rewards":[r],"flaps_used":1,"flaps_left":999}
//   {"op":"flap","x":[..],"repeat":3}   -> reward = mean of 3 flaps of x (each counted)
//   {"op":"mean","x":[..]}              -> {"ok":true}: the optimiser's current recommendation, whose
//                                          noise-free reward --trace records (never shown to it)
//   {"op":"quit"}                       -> {"ok":true,"flaps_used":n}, and the service ends
// Anything wrong -> {"ok":false,"error":"what was wrong and what would be right"}; the service
// keeps serving (only quit and end of input end it).
#pragma once

#include <cstdio>
#include <string>

#include "heave/bench/tasks.hpp"

namespace heave::bench {

class EvaluateService {
 public:
  // `trace` (may be null) receives CSV lines "flaps,fraction" of the reported mean's noise-free
  // reward relative to the task's optimum (`optimum`, or computed when <= 0), every `trace_every` flaps.
  EvaluateService(FlapTask& task, long budget, std::FILE* trace = nullptr, long trace_every = 25, double optimum = 0.0);

  std::string handle(const std::string& line);  // one request -> one response (no newline)
  bool finished() const { return finished_; }
  long flaps_used() const { return task_.flaps(); }
  void finish_trace();  // the final point, at the flaps spent

 private:
  std::string on_flap(const void* request);
  void after_flap();

  FlapTask& task_;
  long budget_;
  std::FILE* trace_;
  long trace_every_;
  double optimum_ = 1.0;
  Eigen::VectorXd mean_;
  long last_traced_ = -1;
  double last_fraction_ = 0.0;
  Eigen::VectorXd last_traced_x_;
  bool finished_ = false;
};

}  // namespace heave::bench
