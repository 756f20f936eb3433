// heave evaluate: the simulated rig as an evaluation service over JSON lines on stdin/stdout, so
// an optimiser of one's own (scripts/cmaes_driver.py drives Debian's python3-cmaes through it)
// can spend noisy flaps ask/tell style. Protocol: evaluate_service.hpp and docs/benchmarks.md.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "heave/bench/evaluate_service.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

struct EvaluateOptions {
  std::string task = "rigid";
  std::uint64_t seed = 1;
  long budget = 1000;
  double noise = 1.0;
  std::string trace;
  long trace_every = 25;
  std::optional<double> optimum;  // unset: the noise-free optimum, found by NLopt
};

void run_evaluate(const EvaluateOptions& o, int& exit_code) {
  const auto kind = bench::parse_task(o.task);
  if (!kind) throw UsageError("--task: unknown task '" + o.task + "' (expected rigid, rubber, pitching or bowl)");
  if (o.budget < 1) throw UsageError("--budget: " + std::to_string(o.budget) + " (expected at least 1 flap)");
  if (!(o.noise >= 0.0)) throw UsageError("--noise: expected >= 0 (0 = noise-free, 1 = default)");
  if (o.trace_every < 1) throw UsageError("--trace-every: expected at least 1 flap");
  // The trace divides by the optimum: 0 or less is no 100 %, and without --trace nothing reads it.
  if (o.optimum && !(*o.optimum > 0.0))
    throw UsageError("--optimum: " + std::to_string(*o.optimum) +
                     " is not a reward to scale the trace by (expected > 0; leave it out for the NLopt optimum)");
  if (o.optimum && o.trace.empty()) throw UsageError("--optimum scales the --trace file; give --trace FILE too");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace(nullptr, &std::fclose);
  if (!o.trace.empty()) {
    trace.reset(std::fopen(o.trace.c_str(), "w"));
    if (!trace) throw UsageError("--trace: cannot write '" + o.trace + "'");
  }
  bench::FlapTask task(*kind, o.seed, o.noise);
  bench::EvaluateService service(task, o.budget, trace.get(), o.trace_every, o.optimum.value_or(0.0));
  std::string line;
  while (!service.finished() && std::getline(std::cin, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank lines are not requests
    std::cout << service.handle(line) << '\n' << std::flush;
  }
  service.finish_trace();
  exit_code = 0;
}

}  // namespace

void add_evaluate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Serve noisy flaps of the simulated rig over JSON lines on stdin/stdout (for external optimisers)");
  cmd->add_option("--task", o->task, "rigid | rubber | pitching | bowl")->capture_default_str();
  add_seed_option(cmd, o->seed, "seed of the plant's (or bowl's) noise");
  cmd->add_option("--budget", o->budget, "flaps the client may spend")->capture_default_str();
  cmd->add_option("--noise", o->noise, "noise level: 0 = none, 1 = default")->capture_default_str();
  cmd->add_option("--trace", o->trace, "CSV of the reported mean's noise-free reward / optimum against flaps");
  cmd->add_option("--trace-every", o->trace_every, "flaps between trace points")->capture_default_str();
  cmd->add_option("--optimum", o->optimum,
                  "the trace's 100 % (default: the noise-free optimum, found by NLopt at start)");
  cmd->callback([o, &exit_code] { run_evaluate(*o, exit_code); });
}

}  // namespace heave::cli
