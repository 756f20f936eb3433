// The fit (fit.hpp, docs/sysid.md §3).
#include "heave/sysid/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <glog/logging.h>

#include "heave/sysid/polish.hpp"
#include "heave/sysid/segment_cost.hpp"

#include "residual_stats.hpp"

namespace heave::sysid {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMadToSigma = 1.4826;  // Gaussian rms from the median absolute deviation
constexpr double kMadSeFactor = 1.67;   // the MAD's standard error against the rms' (Gaussian)
constexpr double kMinScale = 1e-6;      // a noise-free log still gets a finite scale
constexpr double kAtBound = 1e-3;       // relative distance from a bound that counts as on it
constexpr double kPolishStep = 0.1;     // the polish' first trust radius: 10 % of each parameter
// What mostly the spin-down identifies (docs/sysid.md §1): held at START in the second start's first solve.
constexpr std::array<Param, 4> kSpinDownParams = {Param::BaseDrag, Param::BearingViscous, Param::SlipRing,
                                                  Param::SpinDown};

class Fitter {
 public:
  Fitter(const sim::PlantConfig& start, const LogData& data, const FitOptions& o) : o_(o) {
    setup_.start = start;
    setup_.scales = &scales_;
    setup_.step = o.relative_step;
    setup_.huber_delta = o.huber_delta;
    setup_.threads = o.threads;
    for (const Segment& s : data.segments) models_.emplace_back(s);
    for (int k = 0; k < kNumParams; ++k) {
      const ParamInfo& pi = info(static_cast<Param>(k));
      const double v = std::clamp(get(start, static_cast<Param>(k)), pi.lo, pi.hi);
      setup_.scale[static_cast<std::size_t>(k)] = v;
      x_[static_cast<std::size_t>(k)] = 1.0;
    }
    for (Param p : o.params) free_[static_cast<std::size_t>(p)] = true;
  }

  // Unscaled residuals at x_, split by signal (the wing speed while the plate moves and while it
  // rests), and the force residual's differences at rest ticks.
  void residuals(std::vector<double>& force, std::vector<double>& rate, std::vector<double>& coast,
                 std::vector<double>* rest_diff) const {
    std::array<const double*, kNumParams> ptr{};
    for (int k = 0; k < kNumParams; ++k) ptr[static_cast<std::size_t>(k)] = &x_[static_cast<std::size_t>(k)];
    const sim::PlantConfig c = setup_.config(ptr.data());
    force.clear();
    rate.clear();
    coast.clear();
    for (const SegmentModel& m : models_) {
      std::vector<double> r(static_cast<std::size_t>(m.force_residuals() + m.rate_residuals()));
      m.residuals(c, r.data(), setup_.gust_filter);
      force.insert(force.end(), r.begin(), r.begin() + m.force_residuals());
      for (int i = 0; i < m.rate_residuals(); ++i)
        (m.rate_at_rest()[static_cast<std::size_t>(i)] ? coast : rate)
            .push_back(r[static_cast<std::size_t>(m.force_residuals() + i)]);
      if (!rest_diff) continue;
      const Prediction p = m.predict(c, setup_.gust_filter);
      for (int i : m.rest_ticks()) {
        const auto u = static_cast<std::size_t>(i);
        rest_diff->push_back((p.raw_measured_force_N[u] - p.raw_force_N[u]) -
                             (p.raw_measured_force_N[u - 1] - p.raw_force_N[u - 1]));
      }
    }
  }

  // Each signal's robust scale at x_; with weigh_coast off the coasting wing shares the moving one's.
  void rescale() {
    std::vector<double> f, r, c;
    residuals(f, r, c, nullptr);
    scales_.force = std::max(kMadToSigma * median_abs(f), kMinScale);
    if (!weigh_coast_) r.insert(r.end(), c.begin(), c.end());
    scales_.rate = std::max(kMadToSigma * median_abs(r), kMinScale);
    // The coasting wing's scale is its noise, not the model's misfit (which is smooth over a
    // spin-down): from the differences of neighbouring residuals, whose windows share no end, / sqrt 2
    // (as the force's noise at rest, docs/sysid.md §1). Once both the wing and the model have
    // stopped the residuals are exactly 0 and say nothing of the noise.
    std::vector<double> dc;
    for (std::size_t i = 1; i < c.size(); ++i)
      if (c[i] != 0.0 || c[i - 1] != 0.0) dc.push_back(c[i] - c[i - 1]);
    scales_.coast =
        weigh_coast_ && !dc.empty() ? std::max(kMadToSigma * median_abs(dc) / std::sqrt(2.0), kMinScale) : scales_.rate;
  }

  // Solves with the free parameters and computes their covariance; false when it is rank-deficient.
  bool solve(Eigen::MatrixXd& cov, int& iterations) {
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    for (int k = 0; k < kNumParams; ++k) {
      const auto u = static_cast<std::size_t>(k);
      const ParamInfo& pi = info(static_cast<Param>(k));
      problem.AddParameterBlock(&x_[u], 1);
      problem.SetParameterLowerBound(&x_[u], 0, pi.lo / setup_.scale[u]);
      problem.SetParameterUpperBound(&x_[u], 0, pi.hi / setup_.scale[u]);
    }
    std::vector<double*> blocks;
    for (double& v : x_) blocks.push_back(&v);
    for (const SegmentModel& m : models_) problem.AddResidualBlock(new SegmentCost(m, setup_), nullptr, blocks);
    for (int k = 0; k < kNumParams; ++k)
      if (!free_[static_cast<std::size_t>(k)]) problem.SetParameterBlockConstant(&x_[static_cast<std::size_t>(k)]);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = o_.max_iterations;
    so.num_threads = o_.threads;
    so.minimizer_progress_to_stdout = o_.progress;
    so.logging_type = o_.progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
    so.function_tolerance = 1e-7;
    so.parameter_tolerance = 1e-6;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    iterations += static_cast<int>(summary.iterations.size());
    std::vector<const double*> free_blocks;
    for (int k = 0; k < kNumParams; ++k)
      if (free_[static_cast<std::size_t>(k)]) free_blocks.push_back(&x_[static_cast<std::size_t>(k)]);
    cov.resize(static_cast<Eigen::Index>(free_blocks.size()), static_cast<Eigen::Index>(free_blocks.size()));
    if (free_blocks.empty()) return true;
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = o_.threads;
    ceres::Covariance covariance(co);
    if (!covariance.Compute(free_blocks, &problem)) return false;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(cov.rows(), cov.cols());
    if (!covariance.GetCovarianceMatrix(free_blocks, c.data())) return false;
    cov = c;
    return true;
  }

  // Columns of the scaled residuals' Jacobian for the free parameters (central differences); rows
  // of the wing speed flagged in `speed_row`.
  Eigen::MatrixXd jacobian(std::vector<char>* speed_row = nullptr) const {
    std::vector<int> cols;
    for (int k = 0; k < kNumParams; ++k)
      if (free_[static_cast<std::size_t>(k)]) cols.push_back(k);
    Eigen::Index rows = 0;
    for (const SegmentModel& m : models_) rows += m.force_residuals() + m.rate_residuals();
    Eigen::MatrixXd J(rows, static_cast<Eigen::Index>(cols.size()));
    if (speed_row) speed_row->assign(static_cast<std::size_t>(rows), 0);
    std::array<const double*, kNumParams> ptr{};
    for (int k = 0; k < kNumParams; ++k) ptr[static_cast<std::size_t>(k)] = &x_[static_cast<std::size_t>(k)];
    Eigen::Index row = 0;
    for (const SegmentModel& m : models_) {
      const SegmentCost cost(m, setup_);
      const int n = cost.num_residuals();
      std::vector<double> r(static_cast<std::size_t>(n));
      std::vector<std::vector<double>> jac(kNumParams);
      std::array<double*, kNumParams> jp{};
      for (int k : cols) {
        jac[static_cast<std::size_t>(k)].resize(static_cast<std::size_t>(n));
        jp[static_cast<std::size_t>(k)] = jac[static_cast<std::size_t>(k)].data();
      }
      cost.Evaluate(ptr.data(), r.data(), jp.data());
      for (std::size_t c = 0; c < cols.size(); ++c)
        for (int i = 0; i < n; ++i)
          J(row + i, static_cast<Eigen::Index>(c)) =
              jac[static_cast<std::size_t>(cols[c])][static_cast<std::size_t>(i)];
      if (speed_row) std::fill(speed_row->begin() + row + m.force_residuals(), speed_row->begin() + row + n, char{1});
      row += n;
    }
    return J;
  }

  void drop(Param p, const std::string& why) {
    const auto u = static_cast<std::size_t>(p);
    free_[u] = false;
    x_[u] = 1.0;
    dropped_[u] = why;
  }

  FitResult run();

 private:
  std::vector<int> free_columns() const;
  std::array<double, 2> signal_weights() const;
  Eigen::MatrixXd sandwich(const Eigen::MatrixXd& bread) const;
  double cost(const Scales& s) const;
  void first_pass_from(bool hold_friction);
  void first_pass(FitResult& out);
  void autocorrelation(FitResult& out);  // the residuals' at x_, into tau_ and `out`
  void gust_stage(FitResult& out);
  void screen_sensitivity();
  bool drop_one(bool full_rank, const Eigen::MatrixXd& cov);
  Eigen::MatrixXd refine();
  void collect(const Eigen::MatrixXd& cov, FitResult& out) const;
  void finish(FitResult& out) const;

  FitOptions o_;
  Setup setup_;
  Scales scales_;
  std::vector<SegmentModel> models_;
  std::array<double, kNumParams> x_{};
  std::array<bool, kNumParams> free_{};
  std::array<std::string, kNumParams> dropped_{};
  std::array<double, 2> tau_{1.0, 1.0};  // the force's and the wing speed's integrated autocorrelation times
  bool weigh_coast_ = false;
  int iterations_ = 0;
};

std::string pct(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g %%", 100.0 * v);
  return b;
}

std::vector<int> Fitter::free_columns() const {
  std::vector<int> cols;
  for (int k = 0; k < kNumParams; ++k)
    if (free_[static_cast<std::size_t>(k)]) cols.push_back(k);
  return cols;
}

// Each signal's weight in the standard errors (fit.hpp): its robust residuals' variance in
// noise-scale units times its own autocorrelation time; the force's, then the wing speed's.
std::array<double, 2> Fitter::signal_weights() const {
  std::vector<double> f, r, c;
  residuals(f, r, c, nullptr);
  const double d = o_.huber_delta;
  double sf = 0.0, sr = 0.0;
  for (double v : f) sf += huber_rho(v / scales_.force, d);
  for (double v : r) sr += huber_rho(v / scales_.rate, d);
  for (double v : c) sr += huber_rho(v / scales_.coast, d);
  const auto nf = static_cast<double>(f.size()), nr = static_cast<double>(r.size() + c.size());
  const double dof_share = 1.0 - static_cast<double>(free_columns().size()) / std::max(1.0, nf + nr);
  return {tau_[0] * sf / std::max(1.0, nf * dof_share), tau_[1] * sr / std::max(1.0, nr * dof_share)};
}

// The parameters' covariance from the solver's (JᵀJ)⁻¹, `bread`, with each residual weighted by its
// signal's variance and autocorrelation time: bread · Σ w_s J_sᵀ J_s · bread. One weight for both
// signals would give w · bread, the usual scaled covariance.
Eigen::MatrixXd Fitter::sandwich(const Eigen::MatrixXd& bread) const {
  std::vector<char> speed;
  Eigen::MatrixXd J = jacobian(&speed);
  const std::array<double, 2> w = signal_weights();
  for (Eigen::Index i = 0; i < J.rows(); ++i) J.row(i) *= std::sqrt(w[speed[static_cast<std::size_t>(i)] ? 1 : 0]);
  return bread * (J.transpose() * J) * bread;
}

// The robust cost of the residuals at x_ under the scales `s` (Huber, as the solver's).
double Fitter::cost(const Scales& s) const {
  std::vector<double> f, r, c;
  residuals(f, r, c, nullptr);
  const double d = o_.huber_delta;
  double sum = 0.0;
  for (double v : f) sum += huber_rho(v / s.force, d);
  for (double v : r) sum += huber_rho(v / s.rate, d);
  for (double v : c) sum += huber_rho(v / s.coast, d);
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

// One start of the first pass: a solve from x_ with START's scales (the second start holds what
// the spin-down identifies, kSpinDownParams, in a solve before it), then new scales.
void Fitter::first_pass_from(bool hold_friction) {
  Eigen::MatrixXd cov;
  rescale();
  if (hold_friction) {
    const std::array<bool, kNumParams> keep = free_;
    for (Param p : kSpinDownParams) free_[static_cast<std::size_t>(p)] = false;
    solve(cov, iterations_);
    free_ = keep;
    rescale();
  }
  solve(cov, iterations_);
  rescale();
}

// A first pass from START (START's misfit makes its scales too loose), new scales, and the
// residuals' autocorrelation time. Two starts, the lower final cost kept (docs/sysid.md §3): the
// coasting wing's tight scale can pull a fit from START into another basin before the force
// model has moved, so the second start fits everything but the spin-down's parameters first.
void Fitter::first_pass(FitResult& out) {
  std::vector<double> f, r, c;
  residuals(f, r, c, nullptr);
  out.start_rms_force_N = rms(f);
  r.insert(r.end(), c.begin(), c.end());
  out.start_rms_rate_radps = rms(r);
  out.residuals = static_cast<int>(f.size() + r.size());
  weigh_coast_ = o_.weigh_coast;
  const std::array<double, kNumParams> start = x_;
  first_pass_from(false);
  const std::array<double, kNumParams> x1 = x_;
  const Scales s1 = scales_;
  x_ = start;
  first_pass_from(true);
  const std::array<double, kNumParams> x2 = x_;
  const Scales s2 = scales_;
  // Both costs under one set of scales, each signal's tighter (a worse fit's looser scales would
  // make its cost look lower).
  const Scales common{std::min(s1.force, s2.force), std::min(s1.rate, s2.rate), std::min(s1.coast, s2.coast)};
  out.start_costs[1] = cost(common);
  x_ = x1;
  out.start_costs[0] = cost(common);
  out.start_kept = out.start_costs[1] < out.start_costs[0] ? 1 : 0;
  x_ = out.start_kept == 1 ? x2 : x1;
  scales_ = out.start_kept == 1 ? s2 : s1;
  autocorrelation(out);
}

void Fitter::autocorrelation(FitResult& out) {
  std::vector<double> f, r, c;
  residuals(f, r, c, nullptr);
  for (double& v : f) v /= scales_.force;
  for (double& v : r) v /= scales_.rate;
  for (double& v : c) v /= scales_.coast;
  r.insert(r.end(), c.begin(), c.end());
  tau_ = {integrated_autocorrelation(f), integrated_autocorrelation(r)};
  out.autocorrelation_force = tau_[0];
  out.autocorrelation_rate = tau_[1];
}

// The turbulence as a process (FitOptions::gust_filter, docs/sysid.md §3): from the first pass'
// estimate, the model with the gust filter, new scales, a derivative-free polish of the free
// parameters under them, and the scales and autocorrelation again.
void Fitter::gust_stage(FitResult& out) {
  setup_.gust_filter = true;
  out.gust_filter = true;
  rescale();
  Eigen::MatrixXd cov;
  solve(cov, iterations_);
  rescale();
  const Scales s = scales_;
  const std::vector<int> cols = free_columns();
  std::vector<double> x, lo, hi;
  for (int k : cols) {
    const auto u = static_cast<std::size_t>(k);
    const ParamInfo& pi = info(static_cast<Param>(k));
    x.push_back(x_[u]);
    lo.push_back(std::max(1.0 / o_.polish_span, pi.lo / setup_.scale[u]));
    hi.push_back(std::min(o_.polish_span, pi.hi / setup_.scale[u]));
  }
  const auto cost_at = [&](const std::vector<double>& v) {
    for (std::size_t j = 0; j < cols.size(); ++j) x_[static_cast<std::size_t>(cols[j])] = v[j];
    return cost(s);
  };
  const PolishResult p = polish(cost_at, x, lo, hi, o_.polish_evaluations, kPolishStep);
  for (std::size_t j = 0; j < cols.size(); ++j) x_[static_cast<std::size_t>(cols[j])] = x[j];
  out.polish_cost_before = p.cost_before;
  out.polish_cost_after = p.cost_after;
  out.polish_evaluations = p.evaluations;
  out.polish_stop = p.stop;
  rescale();
  autocorrelation(out);
}

// Sensitivity: the conditional standard error of each free parameter (docs/sysid.md §3).
void Fitter::screen_sensitivity() {
  std::vector<char> speed;
  const Eigen::MatrixXd J = jacobian(&speed);
  const std::array<double, 2> w = signal_weights();
  int c = 0;
  for (int k : free_columns()) {
    double jj = 0.0, meat = 0.0;  // the sandwich of one column (every other parameter held)
    for (Eigen::Index i = 0; i < J.rows(); ++i) {
      const double a = J(i, c) * J(i, c);
      jj += a;
      meat += w[speed[static_cast<std::size_t>(i)] ? 1 : 0] * a;
    }
    ++c;
    const double cond_se = std::sqrt(meat) / std::max(jj, 1e-300);
    if (cond_se > o_.max_conditional_rel_se)
      drop(static_cast<Param>(k), "sensitivity too low: its standard error with every other parameter held is " +
                                      pct(cond_se) + " (threshold " + pct(o_.max_conditional_rel_se) + ")");
  }
}

// One identifiability check after a solve (`cov`: the sandwich, when of full rank): the parameter it
// drops, or none.
bool Fitter::drop_one(bool full_rank, const Eigen::MatrixXd& cov) {
  const std::vector<int> cols = free_columns();
  if (!full_rank) {
    const Eigen::MatrixXd J = jacobian();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J.transpose() * J);
    Eigen::Index worst = 0;
    es.eigenvectors().col(0).cwiseAbs().maxCoeff(&worst);
    drop(static_cast<Param>(cols[static_cast<std::size_t>(worst)]),
         "rank-deficient covariance: it carries the direction the data do not determine");
    return true;
  }
  // An estimate the data push onto its physical bound has no meaningful standard error.
  for (int k : cols) {
    const auto u = static_cast<std::size_t>(k);
    const ParamInfo& pi = info(static_cast<Param>(k));
    const double v = x_[u] * setup_.scale[u];
    if (v <= pi.lo * (1.0 + kAtBound) || v >= pi.hi * (1.0 - kAtBound)) {
      drop(static_cast<Param>(k), "the data push it onto its physical bound (" + std::string(pi.bound) + ")");
      return true;
    }
  }
  Eigen::Index worst = -1;
  double worst_se = o_.max_relative_se;
  for (Eigen::Index c = 0; c < cov.rows(); ++c) {
    const double se =
        std::sqrt(std::max(cov(c, c), 0.0)) / x_[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)])];
    if (se > worst_se) {
      worst_se = se;
      worst = c;
    }
  }
  if (worst < 0) return false;
  drop(static_cast<Param>(cols[static_cast<std::size_t>(worst)]),
       "standard error " + pct(worst_se) + " of its value (threshold " + pct(o_.max_relative_se) + ")");
  return true;
}

// Fits, checks and drops until every free parameter passes; the scaled covariance of the rest.
Eigen::MatrixXd Fitter::refine() {
  Eigen::MatrixXd cov;
  for (int round = 0; round <= kNumParams; ++round) {
    if (free_columns().empty()) break;
    const bool full_rank = solve(cov, iterations_);
    if (full_rank) cov = sandwich(cov);
    if (!drop_one(full_rank, cov)) break;
  }
  return cov;
}

void Fitter::collect(const Eigen::MatrixXd& cov, FitResult& out) const {
  const std::vector<int> cols = free_columns();
  out.fitted = setup_.start;
  const auto col = [&cols](Param p) {
    return static_cast<Eigen::Index>(std::find(cols.begin(), cols.end(), static_cast<int>(p)) - cols.begin());
  };
  const auto n = static_cast<Eigen::Index>(o_.params.size());
  out.covariance = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Param p = o_.params[static_cast<std::size_t>(i)];
    const auto u = static_cast<std::size_t>(p);
    Estimate e{p, get(setup_.start, p), x_[u] * setup_.scale[u], kNaN, free_[u], dropped_[u]};
    e.value = e.identifiable ? e.value : e.start;
    if (e.identifiable) set(out.fitted, p, e.value);
    for (Eigen::Index j = 0; j < n && e.identifiable; ++j) {
      const Param q = o_.params[static_cast<std::size_t>(j)];
      const auto v = static_cast<std::size_t>(q);
      if (free_[v]) out.covariance(i, j) = cov(col(p), col(q)) * setup_.scale[u] * setup_.scale[v];
    }
    if (e.identifiable) e.se = std::sqrt(std::max(out.covariance(i, i), 0.0));
    out.estimates.push_back(e);
  }
  for (std::size_t a = 0; a < cols.size(); ++a)
    for (std::size_t b = a + 1; b < cols.size(); ++b) {
      const auto ia = static_cast<Eigen::Index>(a), ib = static_cast<Eigen::Index>(b);
      const double rr = cov(ia, ib) / std::sqrt(cov(ia, ia) * cov(ib, ib));
      if (std::abs(rr) > o_.correlation_warning)
        out.correlated.push_back({static_cast<Param>(cols[a]), static_cast<Param>(cols[b]), rr});
    }
}

// The noise level from the plate at rest, and the final misfit.
void Fitter::finish(FitResult& out) const {
  std::vector<double> f, r, c, rest;
  residuals(f, r, c, &rest);
  r.insert(r.end(), c.begin(), c.end());
  out.rms_force_N = rms(f);
  out.rms_rate_radps = rms(r);
  out.force_scale_N = scales_.force;
  out.rate_scale_radps = scales_.rate;
  out.coast_scale_radps = scales_.coast;
  out.rest_ticks = static_cast<int>(rest.size());
  const double noise = kMadToSigma * median_abs(rest) / std::sqrt(2.0);
  out.noise_identifiable = out.rest_ticks >= kMinRestTicks;
  out.noise_N = out.noise_identifiable ? noise : setup_.start.load_cell_noise_N;
  out.noise_se_N = out.noise_identifiable ? kMadSeFactor * noise / std::sqrt(2.0 * out.rest_ticks) : kNaN;
  if (out.noise_identifiable) out.fitted.load_cell_noise_N = out.noise_N;
  out.iterations = iterations_;
}

FitResult Fitter::run() {
  const auto t0 = std::chrono::steady_clock::now();
  FitResult out;
  first_pass(out);
  if (o_.gust_filter && setup_.start.turbulence_rel > 0.0) gust_stage(out);
  screen_sensitivity();
  collect(refine(), out);
  finish(out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

FitResult fit(const sim::PlantConfig& start, const LogData& data, const FitOptions& options) {
  if (data.segments.empty()) throw DataError("no segment of raw samples to fit");
  // A rank-deficient covariance is an outcome here (the parameter is reported not identifiable),
  // not an error for Ceres' log to print.
  FLAGS_minloglevel = google::GLOG_FATAL;
  Fitter f(start, data, options);
  return f.run();
}

}  // namespace heave::sysid
