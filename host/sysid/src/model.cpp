// The plant driven with the measured z (model.hpp, docs/sysid.md §1).
#include "heave/sysid/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "heave/common/rig_spec.hpp"
#include "heave/sysid/gust_filter.hpp"

namespace heave::sysid {
namespace {

constexpr double kDt = rig_spec::kTick_s;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kKickRate_radps = 0.05;
constexpr int kMovingTicks = 5;              // a measured spin above this moves a resting model wing
constexpr double kDivergedSpeed_mps = 20.0;  // ten times any rig's wing: the model went unstable

// Bounds from physics (docs/sysid.md §1): coefficients of a flat plate stay within a decade of
// their textbook values, friction of a bearing and a slip ring is positive and below what would
// stop the wing within a flap, time constants are positive and shorter than a day.
constexpr std::array<ParamInfo, kNumParams> kParams = {{
    {Param::BaseDrag, "hydrodynamics", "base_drag_coeff", "", 1e-3, 0.5, "edge drag of a plate, t/c < 0.2"},
    {Param::SeparatedLift, "hydrodynamics", "separated_lift_coeff", "", 0.1, 5.0, "flat plate, A ~ 1"},
    {Param::SeparatedDrag, "hydrodynamics", "separated_drag_coeff", "", 0.1, 5.0, "flat plate, C ~ 1"},
    {Param::AddedMass, "hydrodynamics", "added_mass_coeff", "", 0.1, 5.0, "potential flow gives 1"},
    {Param::BearingViscous, "bearing", "viscous_Nmsprad", "N m s/rad", 1e-6, 1e-2, "ball bearings"},
    {Param::SlipRing, "bearing", "slip_ring_friction_Nm", "N m", 1e-5, 0.05, "slip ring"},
    {Param::WakeDecay, "wake", "decay_s", "s", 0.05, 60.0, "a vortex leaves the path"},
    {Param::SpinDown, "tank", "spin_down_s", "s", 10.0, 1e5, "Ekman spin-down of the tank"},
}};

// z as measured, z-dot by central differences, z-ddot the mean of the central second differences
// at this tick and the one before. The rig's drive holds its torque for a tick, so the sample at
// tick i carries the acceleration of the tick that just ended (i - 1/2); a second difference
// centred on i is half a tick late, and against a force dominated by the plate's inertia that left
// 2.6 % of it unexplained on a noise-free log (docs/sysid.md §1). The second difference is noisy
// (the encoder's 1 um steps), but the model's force is linear in z-ddot and both forces are
// averaged over kForceAverageTicks before they are compared, which telescopes the second
// differences into a difference of two slopes.
std::vector<heave::Waveform::State> kinematics(const std::vector<heave::raw_sample_t>& s) {
  const std::size_t n = s.size();
  std::vector<heave::Waveform::State> out(n);
  const auto second_difference = [&](std::size_t i) {
    return (i > 0 && i + 1 < n) ? (s[i + 1].z_m - 2.0 * s[i].z_m + s[i - 1].z_m) / (kDt * kDt) : 0.0;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double z0 = s[i > 0 ? i - 1 : i].z_m, z1 = s[i].z_m, z2 = s[i + 1 < n ? i + 1 : i].z_m;
    const double span = (i > 0 && i + 1 < n) ? 2.0 * kDt : kDt;
    const double zddot = i > 1 ? 0.5 * (second_difference(i) + second_difference(i - 1)) : second_difference(i);
    out[i] = {z1, (z2 - z0) / span, zddot};
  }
  return out;
}

// The mean of v over [i - h, i + h] from its prefix sums.
double window_mean(const std::vector<double>& prefix, int i, int h) {
  return (prefix[static_cast<std::size_t>(i + h + 1)] - prefix[static_cast<std::size_t>(i - h)]) / (2.0 * h + 1.0);
}

std::vector<double> prefix_sums(const std::vector<double>& v) {
  std::vector<double> p(v.size() + 1, 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) p[i + 1] = p[i] + v[i];
  return p;
}

}  // namespace

const std::array<ParamInfo, kNumParams>& param_table() { return kParams; }
const ParamInfo& info(Param p) { return kParams[static_cast<std::size_t>(p)]; }

double get(const sim::PlantConfig& c, Param p) {
  switch (p) {
    case Param::BaseDrag:
      return c.wing_params.base_drag_coeff;
    case Param::SeparatedLift:
      return c.separated_lift_coeff;
    case Param::SeparatedDrag:
      return c.separated_drag_coeff;
    case Param::AddedMass:
      return c.wing_params.added_mass_coeff;
    case Param::BearingViscous:
      return c.bearing_viscous_Nmsprad;
    case Param::SlipRing:
      return c.slip_ring_friction_Nm;
    case Param::WakeDecay:
      return c.wake_decay_s;
    case Param::SpinDown:
      return c.tank_spin_down_s;
  }
  return kNaN;
}

void set(sim::PlantConfig& c, Param p, double v) {
  switch (p) {
    case Param::BaseDrag:
      c.wing_params.base_drag_coeff = v;
      break;
    case Param::SeparatedLift:
      c.separated_lift_coeff = v;
      break;
    case Param::SeparatedDrag:
      c.separated_drag_coeff = v;
      break;
    case Param::AddedMass:
      c.wing_params.added_mass_coeff = v;
      break;
    case Param::BearingViscous:
      c.bearing_viscous_Nmsprad = v;
      break;
    case Param::SlipRing:
      c.slip_ring_friction_Nm = v;
      break;
    case Param::WakeDecay:
      c.wake_decay_s = v;
      break;
    case Param::SpinDown:
      c.tank_spin_down_s = v;
      break;
  }
}

SegmentModel::SegmentModel(const Segment& segment) : z_(kinematics(segment.samples)) {
  const int n = static_cast<int>(segment.samples.size()), h = kRateWindowTicks / 2;
  force_.reserve(segment.samples.size());
  angle_.reserve(segment.samples.size());
  for (const auto& s : segment.samples) {
    force_.push_back(s.force_N);
    angle_.push_back(s.angle_rad);
  }
  // A wing that is turning when the segment starts moves a count within kMovingTicks (0.25 rad/s
  // and more); one at rest starts at rest, and simulate() gives it the spin it is measured to take.
  int first_move = 1;
  while (first_move < n && angle_[static_cast<std::size_t>(first_move)] == angle_[0]) ++first_move;
  if (n > kRateWindowTicks && first_move <= kMovingTicks)
    initial_rate_radps_ = (angle_[kRateWindowTicks] - angle_[0]) / (kRateWindowTicks * kDt);
  const int first = static_cast<int>(kWarmup_s / kDt);
  const int hf = kForceAverageTicks / 2;
  for (int i = std::max(first, hf); i + hf < n; i += kForceEveryTicks) force_at_.push_back(i);
  for (int i = std::max(first, h); i + h < n; i += kRateEveryTicks) rate_at_.push_back(i);
  std::vector<int> moving_before(static_cast<std::size_t>(n) + 1, 0);  // ticks with the plate moving, prefix
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    moving_before[u + 1] = moving_before[u] + (std::abs(z_[u].zdot_mps) < kRestSpeed_mps ? 0 : 1);
    if (i > 0 && moving_before[u + 1] == moving_before[u - 1]) rest_.push_back(i);
  }
  for (int i : rate_at_)
    rate_rest_.push_back(
        moving_before[static_cast<std::size_t>(i + h + 1)] == moving_before[static_cast<std::size_t>(i - h)] ? 1 : 0);
}

double SegmentModel::duration_s() const { return static_cast<double>(z_.size()) * kDt; }

bool SegmentModel::simulate(const sim::PlantConfig& plant, bool gust_filter, std::vector<double>& force,
                            std::vector<double>& angle) const {
  sim::PlantConfig c = plant;
  c.noise_level = 0.0;
  c.initial_wing_rate_radps = initial_rate_radps_;
  c.initial_crank_angle_rad = std::asin(std::clamp(z_.front().z_m / c.yoke_radius_m, -1.0, 1.0));
  sim::Plant p(c);
  GustFilter gust = gust_filter ? GustFilter(c, p.heaving_mass_kg(), kDt) : GustFilter();
  force.resize(z_.size());
  angle.resize(z_.size());
  // The sample at tick i is what the devices read after the plant's step to that tick's z. The
  // angle is integrated from the rate here (as the plant does) rather than read from truth(),
  // which costs an asin per call in prescribed runs.
  const double inv_radius = 1.0 / rig_spec::kReferenceRadius_m;
  const int h = kRateWindowTicks / 2;
  double theta = 0.0;
  for (std::size_t i = 0; i < z_.size(); ++i) {
    p.step_prescribed(z_[i], kDt);
    sim::Plant::RewardSignals t = p.reward_signals();
    // Rest is a fixed point of a symmetric wing: a kick by hand (or the rig's at START) is an input
    // the model cannot predict, so a resting model wing is given the spin the measured wing takes
    // from rest (not when the model merely stopped sooner than the wing).
    if (i > 0 && i + kRateWindowTicks < z_.size() && t.forward_speed_mps == 0.0 && angle_[i] != angle_[i - 1] &&
        angle_[i - 1] == angle_[i > kRateWindowTicks ? i - kRateWindowTicks : 0]) {
      const double measured = (angle_[i + kRateWindowTicks] - angle_[i - 1]) / ((kRateWindowTicks + 1) * kDt);
      if (std::abs(measured) > kKickRate_radps) {
        p.kick(measured);
        t = p.reward_signals();
      }
    }
    // Multiple shooting: every kResyncTicks the model's wing takes the measured speed again, so a
    // speed error does not drift into the wake's phase for the rest of the segment and each window
    // tests the wing's dynamics from a known start (docs/sysid.md §1).
    if (i % kResyncTicks == 0 && i >= static_cast<std::size_t>(h) && i + h < z_.size()) {
      const double measured = (angle_[i + h] - angle_[i - h]) / (kRateWindowTicks * kDt);
      p.kick(measured - t.forward_speed_mps * inv_radius);
      t = p.reward_signals();
    }
    // Far-off parameters (a trial step of the fit) can make the model unstable: stop before its
    // states overflow (the plant's coefficient table would index with a NaN).
    if (!(std::abs(t.forward_speed_mps) < kDivergedSpeed_mps) || !std::isfinite(t.load_cell_force_N)) return false;
    if (gust.on()) p.impose_gust(gust.update(force_[i] - t.load_cell_force_N, -p.gust_force_z_N()));
    theta += t.forward_speed_mps * inv_radius * kDt;
    force[i] = t.load_cell_force_N;
    angle[i] = theta;
  }
  return true;
}

bool SegmentModel::residuals(const sim::PlantConfig& plant, double* out, bool gust_filter) const {
  std::vector<double> force, angle;
  if (!simulate(plant, gust_filter, force, angle)) {
    std::fill(out, out + force_residuals() + rate_residuals(), kNaN);
    return false;
  }
  for (std::size_t i = 0; i < force.size(); ++i) force[i] = force_[i] - force[i];
  const std::vector<double> prefix = prefix_sums(force);
  for (int i : force_at_) *out++ = window_mean(prefix, i, kForceAverageTicks / 2);
  const int h = kRateWindowTicks / 2;
  const double inv_window = 1.0 / (kRateWindowTicks * kDt);
  for (int i : rate_at_) {
    const auto a = static_cast<std::size_t>(i - h), b = static_cast<std::size_t>(i + h);
    *out++ = ((angle_[b] - angle_[a]) - (angle[b] - angle[a])) * inv_window;
  }
  return true;
}

Prediction SegmentModel::predict(const sim::PlantConfig& plant, bool gust_filter) const {
  Prediction p;
  std::vector<double> angle;
  if (!simulate(plant, gust_filter, p.force_N, angle)) {  // diverged: nothing to compare
    p.force_N.assign(z_.size(), kNaN);
    angle.assign(z_.size(), kNaN);
  }
  const int n = static_cast<int>(z_.size()), h = kRateWindowTicks / 2;
  const double inv_window = 1.0 / (kRateWindowTicks * kDt);
  // Both forces averaged as the residuals average them (the model's raw force carries the second
  // difference's noise).
  const std::vector<double> pm = prefix_sums(force_), pp = prefix_sums(p.force_N);
  const int hf = kForceAverageTicks / 2;
  p.raw_force_N = p.force_N;
  p.raw_measured_force_N = force_;
  p.measured_force_N.assign(z_.size(), kNaN);
  for (int i = hf; i + hf < n; ++i) {
    p.measured_force_N[static_cast<std::size_t>(i)] = window_mean(pm, i, hf);
    p.force_N[static_cast<std::size_t>(i)] = window_mean(pp, i, hf);
  }
  p.t_s.resize(z_.size());
  p.rate_radps.assign(z_.size(), kNaN);
  p.measured_rate_radps.assign(z_.size(), kNaN);
  p.zdot_mps.resize(z_.size());
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    p.t_s[u] = i * kDt;
    p.zdot_mps[u] = z_[u].zdot_mps;
    if (i < h || i + h >= n) continue;
    const auto a = static_cast<std::size_t>(i - h), b = static_cast<std::size_t>(i + h);
    p.rate_radps[u] = (angle[b] - angle[a]) * inv_window;
    p.measured_rate_radps[u] = (angle_[b] - angle_[a]) * inv_window;
  }
  return p;
}

}  // namespace heave::sysid
