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

namespace heave::sysid {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMadToSigma = 1.4826;        // Gaussian rms from the median absolute deviation
constexpr double kMadSeFactor = 1.67;         // the MAD's standard error against the rms' (Gaussian)
constexpr double kMinScale = 1e-6;            // a noise-free log still gets a finite scale
constexpr double kAutocorrelationCut = 0.05;  // sum lags until the autocorrelation falls below this
constexpr int kMaxAutocorrelationLag = 2000;
constexpr double kAtBound = 1e-3;  // relative distance from a bound that counts as on it

// Each signal's robust scale; the cost functions divide by it.
struct Scales {
  double force = 1.0, rate = 1.0;
};

struct Setup {
  sim::PlantConfig start;
  std::array<double, kNumParams> scale{};  // x = value / scale
  const Scales* scales = nullptr;
  double step = 1e-3;
  sim::PlantConfig config(const double* const* x) const {
    sim::PlantConfig c = start;
    for (int k = 0; k < kNumParams; ++k) set(c, static_cast<Param>(k), x[k][0] * scale[static_cast<std::size_t>(k)]);
    return c;
  }
};

// One segment's residuals, all kNumParams parameters as blocks of size 1 (constant ones are held
// by the problem, and Ceres asks no Jacobian for them).
class SegmentCost final : public ceres::CostFunction {
 public:
  SegmentCost(const SegmentModel& model, const Setup& setup) : model_(model), setup_(setup) {
    set_num_residuals(model.force_residuals() + model.rate_residuals());
    for (int k = 0; k < kNumParams; ++k) mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(const double* const* x, double* residuals, double** jacobians) const override {
    eval(x, residuals);
    if (!jacobians) return true;
    const int n = num_residuals();
    std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
    std::array<double, kNumParams> xs{};
    std::array<const double*, kNumParams> ptr{};
    for (int k = 0; k < kNumParams; ++k) {
      xs[static_cast<std::size_t>(k)] = x[k][0];
      ptr[static_cast<std::size_t>(k)] = &xs[static_cast<std::size_t>(k)];
    }
    for (int k = 0; k < kNumParams; ++k) {
      if (!jacobians[k]) continue;
      const auto u = static_cast<std::size_t>(k);
      const double h = setup_.step * std::max(std::abs(x[k][0]), 1e-2);
      xs[u] = x[k][0] + h;
      eval(ptr.data(), hi.data());
      xs[u] = x[k][0] - h;
      eval(ptr.data(), lo.data());
      xs[u] = x[k][0];
      for (int i = 0; i < n; ++i)
        jacobians[k][i] = (hi[static_cast<std::size_t>(i)] - lo[static_cast<std::size_t>(i)]) / (2.0 * h);
    }
    return true;
  }

  void eval(const double* const* x, double* out) const {
    model_.residuals(setup_.config(x), out);
    const int nf = model_.force_residuals(), n = num_residuals();
    for (int i = 0; i < nf; ++i) out[i] /= setup_.scales->force;
    for (int i = nf; i < n; ++i) out[i] /= setup_.scales->rate;
  }

 private:
  const SegmentModel& model_;
  const Setup& setup_;
};

double median_abs(std::vector<double> v) {
  if (v.empty()) return 0.0;
  for (double& a : v) a = std::abs(a);
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double a : v) s += a * a;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

// 1 + 2 sum of the autocorrelation over lags until it falls below kAutocorrelationCut.
double integrated_autocorrelation(const std::vector<double>& r) {
  const auto n = static_cast<int>(r.size());
  double c0 = 0.0;
  for (double a : r) c0 += a * a;
  if (c0 <= 0.0 || n < 10) return 1.0;
  double tau = 1.0;
  for (int lag = 1; lag < std::min(n / 4, kMaxAutocorrelationLag); ++lag) {
    double c = 0.0;
    for (int i = lag; i < n; ++i) c += r[static_cast<std::size_t>(i)] * r[static_cast<std::size_t>(i - lag)];
    const double rho = c / c0;
    if (rho < kAutocorrelationCut) break;
    tau += 2.0 * rho;
  }
  return tau;
}

class Fitter {
 public:
  Fitter(const sim::PlantConfig& start, const LogData& data, const FitOptions& o) : o_(o) {
    setup_.start = start;
    setup_.scales = &scales_;
    setup_.step = o.relative_step;
    for (const Segment& s : data.segments) models_.emplace_back(s);
    for (int k = 0; k < kNumParams; ++k) {
      const ParamInfo& pi = info(static_cast<Param>(k));
      const double v = std::clamp(get(start, static_cast<Param>(k)), pi.lo, pi.hi);
      setup_.scale[static_cast<std::size_t>(k)] = v;
      x_[static_cast<std::size_t>(k)] = 1.0;
    }
    for (Param p : o.params) free_[static_cast<std::size_t>(p)] = true;
  }

  // Unscaled residuals at x_, split by signal, and the force residual at rest ticks' differences.
  void residuals(std::vector<double>& force, std::vector<double>& rate, std::vector<double>* rest_diff) const {
    std::array<const double*, kNumParams> ptr{};
    for (int k = 0; k < kNumParams; ++k) ptr[static_cast<std::size_t>(k)] = &x_[static_cast<std::size_t>(k)];
    const sim::PlantConfig c = setup_.config(ptr.data());
    force.clear();
    rate.clear();
    for (const SegmentModel& m : models_) {
      std::vector<double> r(static_cast<std::size_t>(m.force_residuals() + m.rate_residuals()));
      m.residuals(c, r.data());
      force.insert(force.end(), r.begin(), r.begin() + m.force_residuals());
      rate.insert(rate.end(), r.begin() + m.force_residuals(), r.end());
      if (!rest_diff) continue;
      const Prediction p = m.predict(c);
      for (int i : m.rest_ticks()) {
        const auto u = static_cast<std::size_t>(i);
        rest_diff->push_back((p.raw_measured_force_N[u] - p.raw_force_N[u]) -
                             (p.raw_measured_force_N[u - 1] - p.raw_force_N[u - 1]));
      }
    }
  }

  void rescale() {
    std::vector<double> f, r;
    residuals(f, r, nullptr);
    scales_.force = std::max(kMadToSigma * median_abs(f), kMinScale);
    scales_.rate = std::max(kMadToSigma * median_abs(r), kMinScale);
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
    for (const SegmentModel& m : models_)
      problem.AddResidualBlock(new SegmentCost(m, setup_), new ceres::HuberLoss(o_.huber_delta), blocks);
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

  // Columns of the scaled residuals' Jacobian for the free parameters (central differences).
  Eigen::MatrixXd jacobian() const {
    std::vector<int> cols;
    for (int k = 0; k < kNumParams; ++k)
      if (free_[static_cast<std::size_t>(k)]) cols.push_back(k);
    Eigen::Index rows = 0;
    for (const SegmentModel& m : models_) rows += m.force_residuals() + m.rate_residuals();
    Eigen::MatrixXd J(rows, static_cast<Eigen::Index>(cols.size()));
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
  double variance() const;
  void first_pass(FitResult& out);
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
  double tau_ = 1.0;  // the residuals' integrated autocorrelation time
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

// Residual variance in noise-scale units, times the autocorrelation time (fit.hpp).
double Fitter::variance() const {
  std::vector<double> f, r;
  residuals(f, r, nullptr);
  double s = 0.0;
  for (double v : f) s += (v / scales_.force) * (v / scales_.force);
  for (double v : r) s += (v / scales_.rate) * (v / scales_.rate);
  const auto nfree = static_cast<double>(free_columns().size());
  return tau_ * s / std::max(1.0, static_cast<double>(f.size() + r.size()) - nfree);
}

// A first pass from START (START's misfit makes its scales too loose), new scales, and the
// residuals' autocorrelation time.
void Fitter::first_pass(FitResult& out) {
  std::vector<double> f, r;
  residuals(f, r, nullptr);
  out.start_rms_force_N = rms(f);
  out.start_rms_rate_radps = rms(r);
  out.residuals = static_cast<int>(f.size() + r.size());
  rescale();
  Eigen::MatrixXd cov;
  solve(cov, iterations_);
  rescale();
  residuals(f, r, nullptr);
  for (double& v : f) v /= scales_.force;
  for (double& v : r) v /= scales_.rate;
  tau_ = std::max(integrated_autocorrelation(f), integrated_autocorrelation(r));
  out.autocorrelation_ticks = tau_;
}

// Sensitivity: the conditional standard error of each free parameter (docs/sysid.md §3).
void Fitter::screen_sensitivity() {
  const double s2 = variance();
  const Eigen::MatrixXd J = jacobian();
  int c = 0;
  for (int k : free_columns()) {
    const double cond_se = std::sqrt(s2 / std::max(J.col(c++).squaredNorm(), 1e-300));
    if (cond_se > o_.max_conditional_rel_se)
      drop(static_cast<Param>(k), "sensitivity too low: its standard error with every other parameter held is " +
                                      pct(cond_se) + " (threshold " + pct(o_.max_conditional_rel_se) + ")");
  }
}

// One identifiability check after a solve: the parameter it drops, or none.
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
  const double s2 = variance();
  Eigen::Index worst = -1;
  double worst_se = o_.max_relative_se;
  for (Eigen::Index c = 0; c < cov.rows(); ++c) {
    const double se =
        std::sqrt(std::max(cov(c, c), 0.0) * s2) / x_[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)])];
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
    if (drop_one(full_rank, cov)) continue;
    cov *= variance();
    break;
  }
  return cov;
}

void Fitter::collect(const Eigen::MatrixXd& cov, FitResult& out) const {
  const std::vector<int> cols = free_columns();
  out.fitted = setup_.start;
  for (Param p : o_.params) {
    const auto u = static_cast<std::size_t>(p);
    Estimate e{p, get(setup_.start, p), x_[u] * setup_.scale[u], kNaN, free_[u], dropped_[u]};
    if (e.identifiable) {
      const auto c = static_cast<Eigen::Index>(std::find(cols.begin(), cols.end(), static_cast<int>(p)) - cols.begin());
      e.se = std::sqrt(std::max(cov(c, c), 0.0)) * setup_.scale[u];
      set(out.fitted, p, e.value);
    } else {
      e.value = e.start;
    }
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
  std::vector<double> f, r, rest;
  residuals(f, r, &rest);
  out.rms_force_N = rms(f);
  out.rms_rate_radps = rms(r);
  out.force_scale_N = scales_.force;
  out.rate_scale_radps = scales_.rate;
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
  screen_sensitivity();
  collect(refine(), out);
  finish(out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

std::vector<Param> FitResult::not_identifiable() const {
  std::vector<Param> v;
  for (const Estimate& e : estimates)
    if (!e.identifiable) v.push_back(e.param);
  return v;
}

FitResult fit(const sim::PlantConfig& start, const LogData& data, const FitOptions& options) {
  if (data.segments.empty()) throw DataError("no segment of raw samples to fit");
  // A rank-deficient covariance is an outcome here (the parameter is reported not identifiable),
  // not an error for Ceres' log to print.
  FLAGS_minloglevel = google::GLOG_FATAL;
  Fitter f(start, data, options);
  return f.run();
}

}  // namespace heave::sysid
