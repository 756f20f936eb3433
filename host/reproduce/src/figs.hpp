// The figure functions (one file each, fig_<id>.cpp) and what they share. Private to the library.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "heave/reproduce/figure.hpp"

namespace heave::reproduce::detail {

FigureResult fig_3_3(const FigureContext& ctx);
FigureResult fig_4_1a(const FigureContext& ctx);
FigureResult fig_4_1b(const FigureContext& ctx);
FigureResult fig_4_2(const FigureContext& ctx);
FigureResult fig_4_3(const FigureContext& ctx);
FigureResult fig_4_4(const FigureContext& ctx);
FigureResult fig_5_1(const FigureContext& ctx);
FigureResult fig_5_2(const FigureContext& ctx);
FigureResult fig_5_3(const FigureContext& ctx);
FigureResult fig_5_4(const FigureContext& ctx);

struct MeanSd {
  double mean = 0.0, sd = 0.0, se = 0.0;
};
inline MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x / double(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : 0.0;
  m.se = m.sd / std::sqrt(double(v.size()));
  return m;
}

// printf into a std::string.
template <typename... Args>
std::string format(const char* fmt, Args... args) {
  const int n = std::snprintf(nullptr, 0, fmt, args...);
  std::string s(static_cast<std::size_t>(n > 0 ? n : 0), '\0');
  std::snprintf(s.data(), s.size() + 1, fmt, args...);
  return s;
}

// Least-squares line y = a + b x and its R².
struct LineFit {
  double intercept = 0.0, slope = 0.0, r2 = 0.0;
};
inline LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
    syy += y[i] * y[i];
  }
  const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  LineFit f;
  f.slope = vx > 0.0 ? cov / vx : 0.0;
  f.intercept = (sy - f.slope * sx) / n;
  f.r2 = vx > 0.0 && vy > 0.0 ? cov * cov / (vx * vy) : 0.0;
  return f;
}

}  // namespace heave::reproduce::detail
