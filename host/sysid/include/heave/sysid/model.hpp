// The model a fit adjusts (docs/sysid.md §1): the plant's own equations (heave/sim/plant.hpp), driven
// with the *measured* z(t) (Plant::step_prescribed; z-dot by central differences of the encoder's z,
// z-ddot that of the tick that just ended, model.cpp), noise-free, from the wing rate measured at the segment's start.
// It predicts the tared load-cell force (averaged over kForceAverageTicks, alike for the measured force) and the wing's
// angular speed (a difference of the wing angle over kRateWindowTicks, alike for the measured angle).
#pragma once

#include <array>
#include <string_view>
#include <vector>

#include "heave/sim/plant.hpp"
#include "heave/sysid/log_data.hpp"

namespace heave::sysid {

// The parameters a fit can adjust: the plant file's table and key, and bounds from physics.
enum class Param { BaseDrag, SeparatedLift, SeparatedDrag, AddedMass, BearingViscous, SlipRing, WakeDecay, SpinDown };
inline constexpr int kNumParams = 8;

struct ParamInfo {
  Param id;
  std::string_view table, key, unit;
  double lo, hi;           // physical bounds
  std::string_view bound;  // why
};
const std::array<ParamInfo, kNumParams>& param_table();
const ParamInfo& info(Param p);
double get(const sim::PlantConfig& c, Param p);
void set(sim::PlantConfig& c, Param p, double value);

inline constexpr int kForceAverageTicks = 21;   // force: mean over 21 ms
inline constexpr int kRateWindowTicks = 50;     // wing speed: angle difference over 50 ms
inline constexpr int kResyncTicks = 4000;       // the model's wing speed is reset to the measured every 4 s
inline constexpr int kForceEveryTicks = 5;      // force residuals at 200 Hz
inline constexpr int kRateEveryTicks = 20;      // speed residuals at 50 Hz
inline constexpr double kWarmup_s = 2.0;        // no residual in a segment's first 2 s (wake, lag states)
inline constexpr double kRestSpeed_mps = 1e-4;  // |z-dot| below: the plate is at rest

// What the model predicts for one segment, per tick.
struct Prediction {
  std::vector<double> t_s;                                // from the segment's first sample
  std::vector<double> force_N, measured_force_N;          // load-cell force, averaged (NaN near the ends)
  std::vector<double> raw_force_N, raw_measured_force_N;  // per tick, not averaged
  std::vector<double> rate_radps, measured_rate_radps;    // wing speed (NaN near the ends)
  std::vector<double> zdot_mps;                           // the smoothed measured z-dot
};

class SegmentModel {
 public:
  explicit SegmentModel(const Segment& segment);

  // gust_filter: the model flies with the turbulence a Kalman filter estimates from the measured
  // force (gust_filter.hpp, docs/sysid.md §1); off, noise-free with no gust.
  Prediction predict(const sim::PlantConfig& plant, bool gust_filter = false) const;
  // Measured minus predicted: force residuals, then wing-speed residuals, unscaled [N], [rad/s].
  int force_residuals() const { return static_cast<int>(force_at_.size()); }
  int rate_residuals() const { return static_cast<int>(rate_at_.size()); }
  // False (and NaN residuals) when the model diverges at these parameters.
  bool residuals(const sim::PlantConfig& plant, double* out, bool gust_filter = false) const;
  // Ticks where the plate is at rest (|z-dot| < kRestSpeed_mps) with the tick before it.
  const std::vector<int>& rest_ticks() const { return rest_; }
  // Per wing-speed residual: 1 when the plate is at rest over its whole window (the wing coasts;
  // docs/sysid.md §1, its noise is the rotary encoder's, not the flapping wing's).
  const std::vector<char>& rate_at_rest() const { return rate_rest_; }
  double duration_s() const;

 private:
  bool simulate(const sim::PlantConfig& plant, bool gust_filter, std::vector<double>& force,
                std::vector<double>& angle) const;

  std::vector<heave::Waveform::State> z_;  // smoothed measured kinematics per tick
  std::vector<double> force_, angle_;      // measured
  std::vector<int> force_at_, rate_at_;    // ticks with a residual
  std::vector<int> rest_;
  std::vector<char> rate_rest_;
  double initial_rate_radps_ = 0.0;
};

}  // namespace heave::sysid
