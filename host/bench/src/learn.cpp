// One benchmark run: an algorithm, a task, a seed, a flap budget (bench_learn.hpp).
#include "heave/bench/learn.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "heave/common/error.hpp"
#include "heave/learning/peers/ars.hpp"
#include "heave/learning/peers/nlopt_peer.hpp"
#include "heave/learning/peers/pgpe.hpp"
#include "heave/learning/peers/spsa.hpp"
#include "heave/learning/weight_perturbation.hpp"

extern char** environ;

namespace heave::bench {

const std::vector<Algo>& all_algorithms() {
  static const std::vector<Algo> all{Algo::WpGaussian,
                                     Algo::WpShell,
                                     Algo::WpReshaped,
                                     Algo::WpReshapedShell,
                                     Algo::WpAntitheticShell,
                                     Algo::WpAntitheticReshapedShell,
                                     Algo::WpCappedReshapedShell,
                                     Algo::Spsa,
                                     Algo::Ars,
                                     Algo::Pgpe,
                                     Algo::Cmaes,
                                     Algo::Bobyqa,
                                     Algo::Sbplx,
                                     Algo::Cobyla};
  return all;
}

std::string algo_name(Algo a) {
  switch (a) {
    case Algo::WpGaussian:
      return "wp-gaussian";
    case Algo::WpShell:
      return "wp-shell";
    case Algo::WpReshaped:
      return "wp-reshaped";
    case Algo::WpReshapedShell:
      return "wp-reshaped-shell";
    case Algo::WpAntitheticShell:
      return "wp-antithetic-shell";
    case Algo::WpAntitheticReshapedShell:
      return "wp-antithetic-reshaped-shell";
    case Algo::WpCappedReshapedShell:
      return "wp-capped-reshaped-shell";
    case Algo::Spsa:
      return "spsa";
    case Algo::Ars:
      return "ars";
    case Algo::Pgpe:
      return "pgpe";
    case Algo::Cmaes:
      return "cmaes";
    case Algo::Bobyqa:
      return "bobyqa";
    case Algo::Sbplx:
      return "sbplx";
    case Algo::Cobyla:
      return "cobyla";
  }
  return "?";
}

std::optional<Algo> parse_algo(const std::string& name) {
  for (Algo a : all_algorithms())
    if (algo_name(a) == name) return a;
  return std::nullopt;
}

namespace {

constexpr double kScales[3] = {0.5, 1.0, 2.0};
bool is_nlopt(Algo a) { return a == Algo::Bobyqa || a == Algo::Sbplx || a == Algo::Cobyla; }
bool is_wp(Algo a) {
  return a == Algo::WpGaussian || a == Algo::WpShell || a == Algo::WpReshaped || a == Algo::WpReshapedShell ||
         a == Algo::WpAntitheticShell || a == Algo::WpAntitheticReshapedShell || a == Algo::WpCappedReshapedShell;
}

// Base values (s = p = 1): the thesis' WP setting, and peers' sizes matched to it (perturbations
// of 0.05 per knot; steps of the same order per flap). kWpRate and kSpsaA are absolute steps, per
// unit of reward; on the wings both step relative to the reward (weight_perturbation.hpp), with the
// rate times the reference reward 2.2, so every wing runs one configuration (relative_rate below).
constexpr double kWpRate = learning::kThesisAbsoluteLearningRate, kWpSigma = 0.05;
constexpr double kSpsaA = 0.1, kSpsaC = 0.05;
constexpr double kArsStep = 0.02, kArsNoise = 0.05;
constexpr double kPgpeRate = 0.2, kPgpeSigma = 0.05;
constexpr double kCmaesSigma = 0.05;
constexpr int kCmaesPopsize = 8;  // CMA-ES' default 4 + ⌊3 ln 5⌋ for N = 5
double nlopt_step(int index) { return 0.1 * std::pow(2.0, (index - 4) / 2.0); }
int cmaes_popsize(double s) { return static_cast<int>(std::lround(kCmaesPopsize * s)); }
// WP's mean step per flap is η σ² ∇r (E[(r − b) z] = σ² ∇r), so at a fixed η a larger σ would also
// be a larger step. The grid's s must mean the step, as a, α and α_μ do for the peers (whose steps
// do not grow with c, ν or σ): η = η₀ s / p² keeps the step at η₀ σ₀² s whatever p is.
double wp_rate(double s, double p) { return kWpRate * s / (p * p); }
// The wings' rewards are positive (an inverse cost of transport), so WP and SPSA step relative to
// them. The bowl's reward is 0 at the start and crosses it: there is no scale to divide by, so they
// take the absolute step there (its rewards are of order 1 by construction, the scale kWpRate is for).
bool steps_relative(const TaskSpec& t) { return t.kind != TaskKind::Bowl; }
double relative_rate(const TaskSpec& t) { return steps_relative(t) ? learning::kRelativeStepReferenceReward : 1.0; }

}  // namespace

double Hyper::step_scale() const { return centre * kScales[index / 3]; }
double Hyper::perturb_scale() const { return centre * kScales[index % 3]; }

// WP's lr is the absolute-equivalent η (per unit of reward); on the wings the learner's relative η
// is that times learning::kRelativeStepReferenceReward (relative_rate), and SPSA's a likewise.
std::string Hyper::label(Algo a) const {
  char buf[96];
  const double s = step_scale(), p = perturb_scale();
  if (is_wp(a))
    std::snprintf(buf, sizeof buf, "lr=%g sigma=%g", wp_rate(s, p), kWpSigma * p);
  else if (a == Algo::Spsa)
    std::snprintf(buf, sizeof buf, "a=%g c=%g", kSpsaA * s, kSpsaC * p);
  else if (a == Algo::Ars)
    std::snprintf(buf, sizeof buf, "alpha=%g nu=%g", kArsStep * s, kArsNoise * p);
  else if (a == Algo::Pgpe)
    std::snprintf(buf, sizeof buf, "alpha_mu=%g sigma0=%g", kPgpeRate * s, kPgpeSigma * p);
  else if (a == Algo::Cmaes)
    std::snprintf(buf, sizeof buf, "popsize=%d sigma0=%g", cmaes_popsize(s), kCmaesSigma * p);
  else
    std::snprintf(buf, sizeof buf, "step=%.4g", centre * nlopt_step(index));
  return buf;
}

namespace {

std::unique_ptr<learning::peers::AskTellOptimizer> make_peer(const RunSpec& r, const TaskSpec& t);

// WP as the thesis ran it (thesis defaults, eq. 4.1 uncapped), online baseline, or the antithetic
// baseline (learner.baseline = "antithetic") for the wp-antithetic-* rows; wp-capped-reshaped-shell
// is heave learn's learner (Session::learner_config): the reshaped shell with its step cap.
class WpAdapter final : public learning::peers::AskTellOptimizer {
 public:
  WpAdapter(const RunSpec& r, const TaskSpec& t) : wp_(config(r, t)) {}
  std::string_view name() const override { return "wp"; }
  Eigen::VectorXd ask() override {
    ask_ = wp_.ask();
    return ask_.policy;
  }
  void tell(const Eigen::VectorXd& /*x*/, double reward) override { wp_.tell(ask_, reward); }
  const Eigen::VectorXd& mean() const override { return wp_.mean(); }
  std::uint64_t iterations() const override { return wp_.updates(); }

 private:
  static learning::WeightPerturbationConfig config(const RunSpec& r, const TaskSpec& t) {
    using learning::SamplerKind;
    auto c = learning::WeightPerturbation::thesis_default(t.x0);
    c.learning_rate = wp_rate(r.hyper.step_scale(), r.hyper.perturb_scale()) * relative_rate(t);
    c.relative_step = steps_relative(t);
    c.sigma = kWpSigma * r.hyper.perturb_scale();
    c.lower = t.box.lower;
    c.upper = t.box.upper;
    c.seed = r.seed;
    c.sampler = r.algo == Algo::WpGaussian                                     ? SamplerKind::Gaussian
                : r.algo == Algo::WpShell || r.algo == Algo::WpAntitheticShell ? SamplerKind::Shell
                : r.algo == Algo::WpReshaped                                   ? SamplerKind::ReshapedGaussian
                                                                               : SamplerKind::ReshapedShell;
    if (r.algo == Algo::WpAntitheticShell || r.algo == Algo::WpAntitheticReshapedShell)
      c.baseline = learning::BaselineMode::Antithetic;
    if (r.algo == Algo::WpCappedReshapedShell) c.max_step = learning::kDefaultMaxStep;
    return c;
  }
  learning::WeightPerturbation wp_;
  learning::Ask ask_;
};

std::unique_ptr<learning::peers::AskTellOptimizer> make_peer(const RunSpec& r, const TaskSpec& t) {
  using namespace learning::peers;
  const double s = r.hyper.step_scale(), p = r.hyper.perturb_scale();
  if (is_wp(r.algo)) return std::make_unique<WpAdapter>(r, t);
  if (r.algo == Algo::Spsa) {
    SpsaConfig c;
    c.a = kSpsaA * s * relative_rate(t);  // SPSA's step is proportional to the reward too: relative
    c.relative_step = steps_relative(t);
    c.c = kSpsaC * p;
    c.A = 0.1 * static_cast<double>(r.budget) / 2.0;  // Spall: ~10 % of the iterations (2 flaps each)
    c.seed = r.seed;
    return std::make_unique<Spsa>(t.x0, t.box, c);
  }
  if (r.algo == Algo::Ars) {
    ArsConfig c;
    c.step = kArsStep * s;
    c.noise = kArsNoise * p;
    c.seed = r.seed;
    return std::make_unique<Ars>(t.x0, t.box, c);
  }
  PgpeConfig c;
  c.mean_rate = kPgpeRate * s;
  c.sigma0 = kPgpeSigma * p;
  c.seed = r.seed;
  return std::make_unique<Pgpe>(t.x0, t.box, c);
}

void run_ask_tell(const RunSpec& r, FlapTask& task, TraceRecorder& trace) {
  auto opt = make_peer(r, task.spec());
  trace.record(0, opt->mean());
  for (long f = 1; f <= r.budget; ++f) {
    const Eigen::VectorXd x = opt->ask();
    opt->tell(x, task.flap(x));
    trace.record(f, opt->mean());
  }
  trace.finish(r.budget, opt->mean());
}

void run_nlopt(const RunSpec& r, FlapTask& task, TraceRecorder& trace) {
  using namespace learning::peers;
  NloptPeerConfig c;
  c.algorithm = r.algo == Algo::Bobyqa  ? NloptPeer::Bobyqa
                : r.algo == Algo::Sbplx ? NloptPeer::Sbplx
                                        : NloptPeer::Cobyla;
  c.initial_step = r.hyper.centre * nlopt_step(r.hyper.index);
  c.budget = r.budget;
  trace.record(0, task.spec().x0);
  const NloptPeerResult res = run_nlopt_peer(
      task.spec().x0, task.spec().box, c, [&task](const Eigen::VectorXd& x) { return task.flap(x); },
      [&trace](long flaps, const Eigen::VectorXd& incumbent) { trace.record(flaps, incumbent); });
  trace.finish(res.flaps, res.incumbent);
}

// CMA-ES: /usr/bin/python3 cmaes_driver.py ... -- heave evaluate ... --trace FILE; the driver is
// the real python3-cmaes library; the trace is written by `heave evaluate` from the means the
// driver reports after each generation.
void run_cmaes(const RunSpec& r, double optimum, RunResult& out) {
  char sigma0[32], opt[40];
  std::snprintf(sigma0, sizeof sigma0, "%.6g", kCmaesSigma * r.hyper.perturb_scale());
  std::snprintf(opt, sizeof opt, "%.17g", optimum);
  const std::string trace = r.scratch_dir + "/cmaes-" + task_name(r.task) + "-s" + std::to_string(r.seed) + "-h" +
                            std::to_string(r.hyper.index) + ".csv";
  std::vector<std::string> args{"/usr/bin/python3",
                                r.cmaes_driver,
                                "--seed",
                                std::to_string(r.seed),
                                "--sigma0",
                                sigma0,
                                "--popsize",
                                std::to_string(cmaes_popsize(r.hyper.step_scale())),
                                "--",
                                r.self_exe,
                                "evaluate",
                                "--task",
                                task_name(r.task),
                                "--seed",
                                std::to_string(r.seed),
                                "--budget",
                                std::to_string(r.budget),
                                "--trace",
                                trace,
                                "--trace-every",
                                std::to_string(r.eval_every),
                                "--optimum",
                                opt};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw heave::Error("cannot start /usr/bin/python3 (install python3-cmaes: scripts/setup.sh)");
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw heave::Error("the CMA-ES driver failed (exit " +
                       std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    long f = 0;
    double frac = 0.0;
    if (std::sscanf(line.c_str(), "%ld,%lf", &f, &frac) == 2) out.trace.push_back({f, frac});
  }
  if (out.trace.empty()) throw heave::Error("the CMA-ES run left no trace in " + trace);
  out.flaps = out.trace.back().flaps;
  std::remove(trace.c_str());
}

}  // namespace

RunResult run_one(const RunSpec& r) {
  RunResult out;
  const auto t0 = std::chrono::steady_clock::now();
  const double optimum = noise_free_optimum(r.task);
  try {
    if (r.algo == Algo::Cmaes) {
      run_cmaes(r, optimum, out);
      // `heave evaluate` primed its own FlapTask: the same seed primes the same way, so ask one here.
      const FlapTask primed(r.task, r.seed);
      out.priming_flaps = primed.priming_flaps();
      out.primed_steady = primed.priming_flaps() == 0 || primed.primed_steady();
    } else {
      FlapTask task(r.task, r.seed);
      out.priming_flaps = task.priming_flaps();
      out.primed_steady = task.priming_flaps() == 0 || task.primed_steady();
      TraceRecorder trace(task, r.eval_every, optimum);
      if (is_nlopt(r.algo))
        run_nlopt(r, task, trace);
      else
        run_ask_tell(r, task, trace);
      out.trace = trace.points();
      out.flaps = task.flaps();
      out.refused = task.refused();
    }
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace heave::bench
