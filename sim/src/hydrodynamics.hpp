// Internal: the separated-flow force coefficient table and small numeric helpers of the plant.
#pragma once

#include <array>
#include <cmath>

namespace heave::sim::detail {

// Vertical (normal-to-plate) force coefficient C_z = C_D sin(a) + C_L cos(a) from Dickinson et al.
// (1999), C_L = 0.225 + 1.58 sin(2.13a - 7.2°), C_D = 1.92 - 1.55 cos(2.04a - 9.82°), tabulated
// over s = sin(a) in [0, 1] so the tick needs neither atan2 nor trig per strip.
class NormalForceTable {
 public:
  static constexpr int kSize = 257;
  NormalForceTable() noexcept {
    for (int i = 0; i < kSize; ++i) {
      const double s = double(i) / double(kSize - 1);
      const double a = std::asin(s);
      const double a_deg = a * 180.0 / 3.14159265358979323846;
      const double deg = 3.14159265358979323846 / 180.0;
      const double cl = 0.225 + 1.58 * std::sin((2.13 * a_deg - 7.2) * deg);
      const double cd = 1.92 - 1.55 * std::cos((2.04 * a_deg - 9.82) * deg);
      table_[i] = cd * s + cl * std::cos(a);
    }
    for (int i = 0; i + 1 < kSize; ++i) slope_[i] = table_[i + 1] - table_[i];  // one load less per lookup
  }
  // Point i and the slope to point i + 1 (for lookups done a vector at a time).
  double value(int i) const noexcept { return table_[i]; }
  double slope(int i) const noexcept { return slope_[i]; }
  // s = sin(angle of attack), clamped to [0, 1].
  double operator()(double s) const noexcept {
    const double x = (s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s)) * double(kSize - 1);
    int i = int(x);
    if (i >= kSize - 1) i = kSize - 2;
    const double f = x - double(i);
    return table_[i] + f * slope_[i];
  }

 private:
  std::array<double, kSize> table_{};
  std::array<double, kSize> slope_{};
};

inline const NormalForceTable& normal_force_table() noexcept {
  static const NormalForceTable table;
  return table;
}

inline double sign(double x) noexcept { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }
inline double clamp(double x, double lo, double hi) noexcept { return x < lo ? lo : (x > hi ? hi : x); }

// Jones' two-state approximation of Wagner's function: 1 - a1 e^{-b1 s} - a2 e^{-b2 s}, s = 2Ut/c.
constexpr double kWagnerA1 = 0.165, kWagnerB1 = 0.0455;
constexpr double kWagnerA2 = 0.335, kWagnerB2 = 0.3;

}  // namespace heave::sim::detail
