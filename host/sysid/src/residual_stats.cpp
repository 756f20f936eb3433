// Statistics of residual series (residual_stats.hpp).
#include "residual_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace heave::sysid {
namespace {
constexpr double kAutocorrelationCut = 0.05;  // sum lags until the autocorrelation falls below this
constexpr int kMaxAutocorrelationLag = 2000;
}  // namespace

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

}  // namespace heave::sysid
