// Statistics of residual series that the fit needs (docs/sysid.md §1, §3): robust scale, rms and
// the integrated autocorrelation time.
#pragma once

#include <vector>

namespace heave::sysid {

double median_abs(std::vector<double> v);  // the median of |v|, 0 when empty
double rms(const std::vector<double>& v);
// 1 + 2 sum of the autocorrelation over lags until it falls below 0.05 (turbulence makes
// neighbouring residuals far from independent, docs/sysid.md §3).
double integrated_autocorrelation(const std::vector<double>& r);

}  // namespace heave::sysid
