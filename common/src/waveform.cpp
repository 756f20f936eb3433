#include "heave/common/waveform.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace heave {
namespace {

constexpr std::size_t N = Waveform::kNumSegments;

// Inverse of the cyclic system M[i-1] + 4 M[i] + M[i+1] = rhs[i] for a periodic cubic spline on a
// uniform grid (C2 at the wrap). Computed once; the matrix is fixed.
const Eigen::Matrix<double, N, N>& cyclic_inverse() {
  static const Eigen::Matrix<double, N, N> inv = [] {
    Eigen::Matrix<double, N, N> m = Eigen::Matrix<double, N, N>::Zero();
    for (std::size_t i = 0; i < N; ++i) {
      m(i, i) = 4.0;
      m(i, (i + 1) % N) = 1.0;
      m(i, (i + N - 1) % N) = 1.0;
    }
    return Eigen::Matrix<double, N, N>(m.inverse());
  }();
  return inv;
}

// Largest |p(u)| for a polynomial a + b u + c u^2 + d u^3 on [0, h].
double cubic_peak(double a, double b, double c, double d, double h) {
  auto p = [&](double u) { return std::abs(a + u * (b + u * (c + u * d))); };
  double best = std::max(p(0.0), p(h));
  // Roots of b + 2c u + 3d u^2.
  const double qa = 3.0 * d, qb = 2.0 * c, qc = b;
  if (std::abs(qa) < 1e-300) {
    if (std::abs(qb) > 1e-300) {
      const double u = -qc / qb;
      if (u > 0.0 && u < h) best = std::max(best, p(u));
    }
    return best;
  }
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return best;
  const double s = std::sqrt(disc);
  for (double u : {(-qb + s) / (2.0 * qa), (-qb - s) / (2.0 * qa)}) {
    if (u > 0.0 && u < h) best = std::max(best, p(u));
  }
  return best;
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

std::optional<Preset> parse_preset(std::string_view name) {
  if (name == "sine") return Preset::Sine;
  if (name == "square") return Preset::Square;
  if (name == "triangle") return Preset::Triangle;
  return std::nullopt;
}

std::string_view preset_name(Preset preset) {
  switch (preset) {
    case Preset::Sine:
      return "sine";
    case Preset::Square:
      return "square";
    case Preset::Triangle:
      return "triangle";
  }
  return "?";
}

Waveform::Waveform() noexcept { build(); }

Waveform::Waveform(const Params& params, double period_s, double amplitude_m) noexcept
    : params_(params), period_s_(period_s), amplitude_m_(amplitude_m) {
  build();
}

Waveform::Params Waveform::preset_params(Preset preset) noexcept {
  switch (preset) {
    case Preset::Sine: {
      Params p{};
      for (std::size_t i = 0; i < kNumParams; ++i) p[i] = std::sin(2.0 * std::numbers::pi * double(i + 1) / 12.0);
      return p;
    }
    // A smoothed square: rises fast, holds near the peak. Knots chosen so the spline stays
    // monotone between 0 and the peak (no ripple, hence no extra extrema and mean |z-dot| = 4A/T).
    case Preset::Square:
      return {0.80, 0.97, 1.0, 0.97, 0.80};
    // The knots of a triangle wave; the spline rounds its corners slightly.
    case Preset::Triangle:
      return {1.0 / 3.0, 2.0 / 3.0, 1.0, 2.0 / 3.0, 1.0 / 3.0};
  }
  return {};
}

Waveform Waveform::from_preset(Preset preset, double period_s, double amplitude_m) noexcept {
  return Waveform(preset_params(preset), period_s, amplitude_m);
}

void Waveform::build() noexcept {
  a_.fill(0.0);
  b_.fill(0.0);
  c_.fill(0.0);
  d_.fill(0.0);
  peak_speed_ = peak_accel_ = 0.0;
  well_formed_ = false;
  const bool finite_inputs = std::isfinite(period_s_) && std::isfinite(amplitude_m_) &&
                             std::all_of(params_.begin(), params_.end(), [](double v) { return std::isfinite(v); });
  const double max_param =
      finite_inputs ? std::abs(*std::max_element(params_.begin(), params_.end(),
                                                 [](double x, double y) { return std::abs(x) < std::abs(y); }))
                    : 0.0;
  if (!finite_inputs || !(period_s_ > 0.0) || !(amplitude_m_ > 0.0) || !(max_param > 1e-12)) {
    h_ = (std::isfinite(period_s_) && period_s_ > 0.0 ? period_s_ : 1.0) / double(N);
    return;
  }
  h_ = period_s_ / double(N);
  // Knot heights, normalised so the largest parameter is 1 (keeps the solve well scaled).
  Eigen::Matrix<double, N, 1> y;
  y(0) = 0.0;
  y(6) = 0.0;
  for (std::size_t i = 0; i < kNumParams; ++i) {
    y(i + 1) = params_[i] / max_param;
    y(i + 7) = -params_[i] / max_param;
  }
  Eigen::Matrix<double, N, 1> rhs;
  for (std::size_t i = 0; i < N; ++i) {
    rhs(i) = 6.0 / (h_ * h_) * (y((i + N - 1) % N) - 2.0 * y(i) + y((i + 1) % N));
  }
  const Eigen::Matrix<double, N, 1> m = cyclic_inverse() * rhs;
  double peak = 0.0;
  for (std::size_t i = 0; i < N; ++i) {
    const double yi = y(i), yn = y((i + 1) % N), mi = m(i), mn = m((i + 1) % N);
    a_[i] = yi;
    b_[i] = (yn - yi) / h_ - h_ * (2.0 * mi + mn) / 6.0;
    c_[i] = mi / 2.0;
    d_[i] = (mn - mi) / (6.0 * h_);
    peak = std::max(peak, cubic_peak(a_[i], b_[i], c_[i], d_[i], h_));
  }
  if (!(peak > 0.0) || !std::isfinite(peak)) return;
  const double scale = amplitude_m_ / peak;
  for (std::size_t i = 0; i < N; ++i) {
    a_[i] *= scale;
    b_[i] *= scale;
    c_[i] *= scale;
    d_[i] *= scale;
    // z-dot = b + 2c u + 3d u^2 is quadratic; z-ddot = 2c + 6d u is linear on the segment.
    peak_speed_ = std::max(peak_speed_, cubic_peak(b_[i], 2.0 * c_[i], 3.0 * d_[i], 0.0, h_));
    peak_accel_ = std::max({peak_accel_, std::abs(2.0 * c_[i]), std::abs(2.0 * c_[i] + 6.0 * d_[i] * h_)});
  }
  well_formed_ = std::isfinite(peak_speed_) && std::isfinite(peak_accel_);
  if (!well_formed_) {
    a_.fill(0.0);
    b_.fill(0.0);
    c_.fill(0.0);
    d_.fill(0.0);
  }
}

Waveform::State Waveform::at(double t_s) const noexcept {
  if (!well_formed_ || !std::isfinite(t_s)) return {};
  // Callers step through one period: skip fmod's cost when t is already in [0, T) (same result).
  double t = t_s >= 0.0 && t_s < period_s_ ? t_s : std::fmod(t_s, period_s_);
  if (t < 0.0) t += period_s_;
  std::size_t i = static_cast<std::size_t>(t / h_);
  if (i >= N) i = N - 1;
  const double u = t - double(i) * h_;
  return {a_[i] + u * (b_[i] + u * (c_[i] + u * d_[i])), b_[i] + u * (2.0 * c_[i] + 3.0 * d_[i] * u),
          2.0 * c_[i] + 6.0 * d_[i] * u};
}

Waveform::Knots Waveform::knots_m() const noexcept {
  Knots k{};
  for (std::size_t i = 0; i < N; ++i) k[i] = a_[i];
  k[N] = a_[0];
  return k;
}

Waveform::Params Waveform::to_params(std::span<const double> values) {
  if (values.size() != kNumParams)
    throw std::invalid_argument(std::string("a waveform has exactly ") + std::to_string(kNumParams) +
                                " shape parameters, not " + std::to_string(values.size()));
  Params p{};
  std::copy(values.begin(), values.end(), p.begin());
  return p;
}

Waveform::Params Waveform::normalized_params() const noexcept {
  Params p{};
  if (!well_formed_) return p;
  for (std::size_t i = 0; i < kNumParams; ++i) p[i] = a_[i + 1] / amplitude_m_;
  return p;
}

std::vector<Violation> Waveform::validate(const WaveformLimits& lim) const {
  std::vector<Violation> out;
  auto add = [&](std::string limit, double value, double bound, std::string msg) {
    out.push_back({std::move(limit), value, bound, std::move(msg)});
  };
  for (std::size_t i = 0; i < kNumParams; ++i) {
    if (!std::isfinite(params_[i]))
      add("non_finite", params_[i], 0.0,
          "parameter p" + std::to_string(i + 1) + " is " + fmt(params_[i]) +
              "; every parameter must be a finite number");
  }
  if (!std::isfinite(period_s_))
    add("non_finite", period_s_, 0.0, "period_s is " + fmt(period_s_) + "; it must be a finite number of seconds");
  if (!std::isfinite(amplitude_m_))
    add("non_finite", amplitude_m_, 0.0,
        "amplitude_m is " + fmt(amplitude_m_) + "; it must be a finite number of metres");
  if (!out.empty()) return out;
  if (std::all_of(params_.begin(), params_.end(), [](double v) { return std::abs(v) <= 1e-12; }))
    add("zero_shape", 0.0, 0.0,
        "all five parameters are zero: the shape has no amplitude to scale; give at least one non-zero knot");
  if (period_s_ < lim.min_period_s || period_s_ > lim.max_period_s)
    add("period_s", period_s_, period_s_ < lim.min_period_s ? lim.min_period_s : lim.max_period_s,
        "period_s = " + fmt(period_s_) + " s is outside the rig's range [" + fmt(lim.min_period_s) + ", " +
            fmt(lim.max_period_s) + "] s");
  if (!(amplitude_m_ > 0.0) || amplitude_m_ > lim.max_amplitude_m)
    add("amplitude_m", amplitude_m_, lim.max_amplitude_m,
        "amplitude_m = " + fmt(amplitude_m_) + " m must be in (0, " + fmt(lim.max_amplitude_m) +
            "] m (the yoke's travel)");
  if (!well_formed_) return out;
  if (peak_speed_ > lim.max_speed_mps)
    add("speed_mps", peak_speed_, lim.max_speed_mps,
        "peak |z-dot| = " + fmt(peak_speed_) + " m/s exceeds the rig's limit " + fmt(lim.max_speed_mps) +
            " m/s (lengthen the period or smooth the shape)");
  if (peak_accel_ > lim.max_accel_mps2)
    add("accel_mps2", peak_accel_, lim.max_accel_mps2,
        "peak |z-ddot| = " + fmt(peak_accel_) + " m/s^2 exceeds the rig's limit " + fmt(lim.max_accel_mps2) +
            " m/s^2 (lengthen the period or smooth the shape)");
  return out;
}

double shape_distance(const Waveform& a, const Waveform& b, int samples) noexcept {
  if (samples < 1) samples = 1;
  double sum = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double s = (double(k) + 0.5) / double(samples);
    const double za = a.amplitude_m() > 0.0 ? a.z(s * a.period_s()) / a.amplitude_m() : 0.0;
    const double zb = b.amplitude_m() > 0.0 ? b.z(s * b.period_s()) / b.amplitude_m() : 0.0;
    sum += (za - zb) * (za - zb);
  }
  return std::sqrt(sum / double(samples));
}

}  // namespace heave
