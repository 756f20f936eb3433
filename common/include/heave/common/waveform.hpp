// The policy waveform of thesis §3.5 and docs/design.md §3.1: height z(t) over one period T as a
// 13-knot periodic (C2 at the wrap) cubic spline at t_i = i*T/12. Knots 0, 6, 12 are zero, knots
// 1..5 are the five parameters p, knots 7..11 are -p, so z(t + T/2) = -z(t). The spline is scaled
// so its peak |z| equals the amplitude: only the shape of p matters.
//
// Evaluation (z, z-dot, z-ddot) is noexcept, allocation-free and safe to call from the 1 kHz tick.
// A waveform built from bad input (non-finite, all-zero shape, non-positive period) evaluates to
// z = 0 everywhere, so NaN can never leave it; validate() says what was wrong.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace heave {

// The rig's kinematic limits a policy must respect. Host and rig both check; the rig has the last word.
struct WaveformLimits {
  double max_amplitude_m = 0.05;  // peak |z| allowed by the yoke's travel [m]
  double max_speed_mps = 1.0;     // peak |z-dot| [m/s]
  double max_accel_mps2 = 40.0;   // peak |z-ddot| [m/s^2]
  double min_period_s = 0.25;     // [s]
  double max_period_s = 10.0;     // [s]
  bool operator==(const WaveformLimits&) const = default;
};

// One violated limit: which one, the value found and the bound it broke.
struct Violation {
  std::string limit;  // "non_finite", "zero_shape", "period_s", "amplitude_m", "speed_mps", "accel_mps2", "num_params"
  double value = 0.0;
  double bound = 0.0;
  std::string message;  // full sentence naming what was wrong and what would be right
};

enum class Preset { Sine, Square, Triangle };
std::optional<Preset> parse_preset(std::string_view name);  // "sine", "square", "triangle"
std::string_view preset_name(Preset preset);

class Waveform {
 public:
  static constexpr std::size_t kNumParams = 5;
  static constexpr std::size_t kNumKnots = 13;
  static constexpr std::size_t kNumSegments = 12;
  using Params = std::array<double, kNumParams>;
  using Knots = std::array<double, kNumKnots>;

  struct State {
    double z_m = 0.0;
    double zdot_mps = 0.0;
    double zddot_mps2 = 0.0;
  };

  // The zero waveform (z = 0 at all times, period 1 s): the safe hold.
  Waveform() noexcept;
  Waveform(const Params& params, double period_s, double amplitude_m) noexcept;
  static Waveform from_preset(Preset preset, double period_s, double amplitude_m) noexcept;
  static Params preset_params(Preset preset) noexcept;
  // The five shape parameters from any contiguous sequence (a learner's vector, a message's field);
  // throws std::invalid_argument unless it holds exactly kNumParams values.
  static Params to_params(std::span<const double> values);

  // Evaluation at any t (wrapped into [0, T)). Never returns a non-finite value.
  State at(double t_s) const noexcept;
  double z(double t_s) const noexcept { return at(t_s).z_m; }

  // False when built from bad input; such a waveform evaluates to zero.
  bool well_formed() const noexcept { return well_formed_; }
  const Params& params() const noexcept { return params_; }
  double period_s() const noexcept { return period_s_; }
  double amplitude_m() const noexcept { return amplitude_m_; }
  Knots knots_m() const noexcept;  // the 13 scaled knot heights [m]
  double peak_speed_mps() const noexcept { return peak_speed_; }
  double peak_accel_mps2() const noexcept { return peak_accel_; }
  // Shape parameters normalised to peak |z| = 1 (the knots 1..5 after scaling, divided by A).
  Params normalized_params() const noexcept;

  // Every violated limit with its value; empty when the waveform may run on the rig.
  std::vector<Violation> validate(const WaveformLimits& limits) const;

 private:
  void build() noexcept;

  Params params_{};
  double period_s_ = 1.0;
  double amplitude_m_ = 0.0;
  bool well_formed_ = false;
  // Per segment i: z = a + b u + c u^2 + d u^3 with u = t - t_i in [0, h), scaled to amplitude.
  std::array<double, kNumSegments> a_{}, b_{}, c_{}, d_{};
  double h_ = 1.0 / 12.0;
  double peak_speed_ = 0.0;
  double peak_accel_ = 0.0;
};

// RMS distance between two waveforms' normalised shapes over one period (scale-free, in units
// of the amplitude): used to say how close a learned waveform is to a preset.
double shape_distance(const Waveform& a, const Waveform& b, int samples = 600) noexcept;

}  // namespace heave
