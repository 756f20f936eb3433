#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <ceres/ceres.h>

#include "heave/learning/gradient_estimate.hpp"
#include "heave/learning/random.hpp"

namespace heave::learning {
namespace {

// One trial's standardised residual (a + gᵀz − r) / s. Linear, so the Jacobian is exact and cheap.
class TrialResidual final : public ceres::CostFunction {
 public:
  TrialResidual(const double* z, int n, double reward, double inv_scale)
      : z_(z), n_(n), reward_(reward), inv_(inv_scale) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(1);
    mutable_parameter_block_sizes()->push_back(n);
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    double pred = p[0][0];
    for (int i = 0; i < n_; ++i) pred += p[1][i] * z_[i];
    residuals[0] = (pred - reward_) * inv_;
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) jacobians[0][0] = inv_;
      if (jacobians[1] != nullptr)
        for (int i = 0; i < n_; ++i) jacobians[1][i] = z_[i] * inv_;
    }
    return true;
  }

 private:
  const double* z_;
  int n_;
  double reward_;
  double inv_;
};

// 1.4826 · median |residual|: the residual σ for Gaussian noise, unmoved by a minority of outliers.
double mad_scale(const Eigen::VectorXd& residuals) {
  std::vector<double> r(residuals.data(), residuals.data() + residuals.size());
  for (double& x : r) x = std::abs(x);
  std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
  return 1.4826 * r[r.size() / 2];
}

ceres::LossFunction* make_loss(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::Huber:
      return new ceres::HuberLoss(1.345);
    case RobustLoss::Cauchy:
      return new ceres::CauchyLoss(2.385);
    case RobustLoss::None:
      return nullptr;
  }
  return nullptr;
}

// Covariance of an M-estimate (Huber 1981, §7.6): K² s² [Σψ²/(m − p)] / (mean ψ′)² (XᵀX)⁻¹,
// ψ and ψ′ of the standardised residuals, K = 1 + (p/m) var ψ′ / (mean ψ′)². With no loss it is
// the least-squares covariance. (Ceres' own Covariance gives (J̃ᵀJ̃)⁻¹ of the loss-corrected
// Jacobian, which omits the ψ² term and understated the spread by ~20 % in our tests.)
void set_covariance(RegressionFit& fit, const Eigen::MatrixXd& design, const Eigen::VectorXd& resid, double scale,
                    RobustLoss loss) {
  const Eigen::Index m = design.rows(), n = design.cols() - 1;
  const std::unique_ptr<ceres::LossFunction> weight_loss(make_loss(loss));
  double psi2 = 0.0, dpsi = 0.0, dpsi2 = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double t = resid[i] / scale;
    double rho[3] = {t * t, 1.0, 0.0};
    if (weight_loss) weight_loss->Evaluate(t * t, rho);
    const double psi = rho[1] * t, dp = rho[1] + 2.0 * t * t * rho[2];
    psi2 += psi * psi;
    dpsi += dp;
    dpsi2 += dp * dp;
  }
  const double md = static_cast<double>(m), p = static_cast<double>(n + 1);
  const double mean_dpsi = dpsi / md, var_dpsi = std::max(dpsi2 / md - mean_dpsi * mean_dpsi, 0.0);
  const double k = 1.0 + p / md * var_dpsi / (mean_dpsi * mean_dpsi);
  const double s2 = scale * scale * (psi2 / (md - p)) / (mean_dpsi * mean_dpsi);
  fit.residual_scale = std::sqrt(s2);
  const Eigen::MatrixXd bread = (design.transpose() * design).ldlt().solve(Eigen::MatrixXd::Identity(n + 1, n + 1));
  fit.covariance = mean_dpsi > 0.0 ? Eigen::MatrixXd(k * k * s2 * bread.bottomRightCorner(n, n))
                                   : Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
}

}  // namespace

RegressionFit fit_linear_reward(const Eigen::MatrixXd& z_rows, const Eigen::VectorXd& rewards, RobustLoss loss) {
  const Eigen::Index m = z_rows.rows(), n = z_rows.cols();
  if (rewards.size() != m)
    throw std::invalid_argument("fit_linear_reward: " + std::to_string(m) + " perturbations but " +
                                std::to_string(rewards.size()) + " rewards (need one each)");
  if (n == 0 || m < n + 2)
    throw std::invalid_argument("fit_linear_reward: " + std::to_string(m) + " trials for " + std::to_string(n) +
                                " parameters; need at least N + 2 = " + std::to_string(n + 2));
  if (!z_rows.allFinite() || !rewards.allFinite()) throw std::invalid_argument("fit_linear_reward: non-finite input");

  // Start from ordinary least squares (also the answer for RobustLoss::None).
  Eigen::MatrixXd design(m, n + 1);
  design << Eigen::VectorXd::Ones(m), z_rows;
  Eigen::VectorXd theta = design.colPivHouseholderQr().solve(rewards);
  const Eigen::MatrixXd zt = z_rows.transpose();  // column i = z_i, contiguous for the residuals
  double a = theta[0];
  Eigen::VectorXd g = theta.tail(n);
  double scale = 1.0;
  // Two rounds: the scale comes from the residuals of the previous fit.
  for (int round = 0; round < 2; ++round) {
    const Eigen::VectorXd resid = design * theta - rewards;
    scale = std::max(mad_scale(resid), 1e-12 * (1.0 + rewards.cwiseAbs().maxCoeff()));
    ceres::Problem problem;
    for (Eigen::Index i = 0; i < m; ++i)
      problem.AddResidualBlock(new TrialResidual(zt.col(i).data(), static_cast<int>(n), rewards[i], 1.0 / scale),
                               make_loss(loss), &a, g.data());
    ceres::Solver::Options opts;
    opts.linear_solver_type = ceres::DENSE_QR;
    opts.logging_type = ceres::SILENT;
    opts.max_num_iterations = 50;
    ceres::Solver::Summary summary;
    ceres::Solve(opts, &problem, &summary);
    theta << a, g;
  }
  RegressionFit fit;
  fit.intercept = a;
  fit.gradient = g;
  fit.samples = static_cast<std::size_t>(m);
  set_covariance(fit, design, design * theta - rewards, scale, loss);
  return fit;
}

RegressionEstimate::RegressionEstimate(std::size_t n, std::size_t window, RobustLoss loss)
    : n_(n), window_(window == 0 ? 4 * n : window), loss_(loss) {
  if (n == 0) throw std::invalid_argument("RegressionEstimate: dimension must be ≥ 1");
  if (window_ < n + 2)
    throw std::invalid_argument("RegressionEstimate: window = " + std::to_string(window_) +
                                " cannot fit N = " + std::to_string(n) + " (need ≥ N + 2)");
}

void RegressionEstimate::observe(const Eigen::VectorXd& z, double reward, const Eigen::VectorXd& /*update*/) {
  if (static_cast<std::size_t>(z.size()) != n_)
    throw std::invalid_argument("RegressionEstimate: z has " + std::to_string(z.size()) + " components, expected " +
                                std::to_string(n_));
  if (!z.allFinite() || !std::isfinite(reward) || z.squaredNorm() == 0.0) return;  // nominal trials carry no slope
  samples_.emplace_back(z, reward);
  while (samples_.size() > window_) samples_.pop_front();
}

RegressionFit RegressionEstimate::fit() const {
  const auto m = static_cast<Eigen::Index>(samples_.size());
  Eigen::MatrixXd zr(m, static_cast<Eigen::Index>(n_));
  Eigen::VectorXd r(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    zr.row(i) = samples_[static_cast<std::size_t>(i)].first.transpose();
    r[i] = samples_[static_cast<std::size_t>(i)].second;
  }
  return fit_linear_reward(zr, r, loss_);
}

std::string RegressionEstimate::save_state() const {
  std::ostringstream os;
  os << samples_.size();
  for (const auto& [z, r] : samples_) {
    for (Eigen::Index i = 0; i < z.size(); ++i) os << ' ' << hex_double(z[i]);
    os << ' ' << hex_double(r);
  }
  return os.str();
}

void RegressionEstimate::restore_state(const std::string& text) {
  std::istringstream is(text);
  std::size_t m = 0;
  if (!(is >> m) || m > window_)
    throw std::invalid_argument("RegressionEstimate::restore_state: bad sample count in '" + text.substr(0, 32) + "'");
  samples_.clear();
  for (std::size_t k = 0; k < m; ++k) {
    Eigen::VectorXd z(static_cast<Eigen::Index>(n_));
    std::string tok;
    for (std::size_t i = 0; i < n_; ++i) {
      is >> tok;
      z[static_cast<Eigen::Index>(i)] = parse_hex_double(tok, "RegressionEstimate z");
    }
    is >> tok;
    samples_.emplace_back(z, parse_hex_double(tok, "RegressionEstimate reward"));
  }
}

}  // namespace heave::learning
