// The plant's dynamics. Per strip (both half-spans are mirror images, so one half is computed and
// doubled): the plate moves through the water at v = (U, w), U = r (wing rate − swirl) and w the
// heave velocity (minus the pitch rate's part at 3/4 chord for the pitching wing) minus the wake's
// vertical velocity met there; the circulatory part of w lags by the Wagner/Jones states. In the
// plate's frame (v_n normal, v_t along the chord, attack angle a, sin a = |v_n| / |v|):
//   normal force     N = 1/2 rho c C_N(a) |v|^2          (attached / separated quasi-steady regimes)
//   chordwise force  T = 1/2 rho c C_T(a) |v|^2          (C_T < 0: leading-edge suction, thrust)
//   skin friction    1/2 rho c v_t (2.656 sqrt(nu |v| / c) + 4.652 nu / c)   (laminar, both sides)
//   edge drag        1/2 rho c C_D0 v_t |v_t|
//   added mass       rho pi c^2 / 4 per span, in the carriage's effective mass
// See docs/sim.md §3.
#include "heave/sim/plant.hpp"

#include <cmath>

#include <Eigen/Core>

#include "heave/common/splitmix64.hpp"
#include "heave/sim/detail/hydrodynamics.hpp"

namespace heave::sim {

using detail::clamp;
using detail::sign;

namespace {
constexpr double kPi = 3.14159265358979323846;

std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }

constexpr double kPitchMountMass_kg = 0.10;  // the pitching wing's gears and mount: they heave but do not pitch
}  // namespace

namespace {
detail::ForceCoefficients coefficients_of(const PlantConfig& c) noexcept {
  detail::ForceCoefficients k;
  k.attached_lift_slope = c.attached_lift_slope_prad;
  k.separated_lift = c.separated_lift_coeff;
  k.separated_drag = c.separated_drag_coeff;
  k.stall_angle_rad = c.stall_angle_rad;
  k.stall_width_rad = c.stall_width_rad > 1e-6 ? c.stall_width_rad : 1e-6;
  return k;
}
}  // namespace

Plant::Plant(const PlantConfig& config) noexcept : config_(config), table_(coefficients_of(config)) {
  const WingParams& w = config_.wing_params;
  const double half = 0.5 * w.span_m;
  const double hub = clamp(w.hub_radius_m, 0.0, 0.9 * half);
  const double dr = (half - hub) / double(kStrips);
  for (int i = 0; i < kStrips; ++i) {
    strips_.r_m[i] = hub + (double(i) + 0.5) * dr;
    strips_.arm[i] = 2.0 * strips_.r_m[i] * dr;
    strips_.span2[i] = 2.0 * dr;
  }
  const double rho = config_.water_density_kgpm3;
  const double wetted = 2.0 * (half - hub);
  added_mass_kg_ = w.added_mass_coeff * rho * kPi * w.chord_m * w.chord_m / 4.0 * wetted;
  yaw_inertia_ =
      w.yaw_inertia_kgm2 > 0.0 ? w.yaw_inertia_kgm2 : w.mass_kg * w.span_m * w.span_m / 12.0 + 2.0e-3;  // + mount
  inv_yaw_inertia_ = 1.0 / yaw_inertia_;
  drag_sqrt_coeff_ = 2.0 * 1.328 * std::sqrt(config_.kinematic_viscosity_m2ps / w.chord_m);
  wake_.reset(strips_.r_m, rho, config_.wake_mixing_height_m, config_.wake_decay_s);
  const double tank_r = config_.tank_radius_m;
  const double swirl_inertia = 0.5 * rho * kPi * tank_r * tank_r * tank_r * tank_r * config_.tank_water_depth_m;
  inv_swirl_inertia_ = swirl_inertia > 0.0 ? 1.0 / swirl_inertia : 0.0;
  inv_spin_down_ = config_.tank_spin_down_s > 0.0 ? 1.0 / config_.tank_spin_down_s : 0.0;
  drag_linear_coeff_ = 2.0 * 2.326 * config_.kinematic_viscosity_m2ps / w.chord_m;
  // Re at the middle of the wetted half-span, from the speed at the reference radius.
  reynolds_per_mps_ = 0.5 * (hub + half) / rig_spec::kReferenceRadius_m * w.chord_m / config_.kinematic_viscosity_m2ps;
  pitch_inertia_ = w.pitch_plate_inertia_kgm2 + 9.0 / 128.0 * kPi * rho * std::pow(w.chord_m, 4) * wetted;
  pitch_mass_kg_ = w.pitching ? w.mass_kg - kPitchMountMass_kg + added_mass_kg_ : 0.0;
  std::uint64_t s = config_.seed;
  for (auto& r : rng_) r = splitmix64(s);
  last_index_revs_ = std::floor(-config_.rotary_index_angle_rad / (2.0 * kPi));
  phi_ = config_.initial_crank_angle_rad;
  z_ = config_.yoke_radius_m * std::sin(phi_);
  thetadot_ = config_.initial_wing_rate_radps;
  finish_step(FluidLoads{}, 0.0, 0.0, 0.0);
}

double Plant::next_uniform() noexcept {  // xoshiro256**, in (0, 1)
  const std::uint64_t result = rotl(rng_[1] * 5, 7) * 9;
  const std::uint64_t t = rng_[1] << 17;
  rng_[2] ^= rng_[0];
  rng_[3] ^= rng_[1];
  rng_[1] ^= rng_[2];
  rng_[0] ^= rng_[3];
  rng_[2] ^= t;
  rng_[3] = rotl(rng_[3], 45);
  return open_unit_interval(result);
}

// Marsaglia's polar method with the spare kept: a point uniform in the unit disc (π/4 of the draws
// land in it) gives two normals for one log, one root and one division, without Box-Muller's sincos.
double Plant::gaussian() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double x = 0.0, y = 0.0, s = 1.0;
  while (s >= 1.0) {  // next_uniform() is in (0, 1), so s > 0
    x = 2.0 * next_uniform() - 1.0;
    y = 2.0 * next_uniform() - 1.0;
    s = x * x + y * y;
  }
  const double scale = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = y * scale;
  has_spare_ = true;
  return x * scale;
}

// The turbulence's correlation time (0.25 s) is 250 ticks, so the process is drawn every
// kTurbulenceHold steps and held between: exact for an Ornstein-Uhlenbeck process at that step,
// and a quarter of the normals (the gaussian and its log were 12 % of a flap's cost).
void Plant::advance_turbulence(double dt) noexcept {
  const double level = config_.noise_level * config_.turbulence_rel;
  if (!(level > 0.0) || !(config_.turbulence_corr_s > 0.0)) {
    turb_ = 0.0;
    return;
  }
  if (dt != ou_dt_) {  // the step is fixed in practice: the exp is taken once
    ou_dt_ = dt;
    ou_decay_ = std::exp(-double(kTurbulenceHold) * dt / config_.turbulence_corr_s);
    ou_gain_ = std::sqrt(1.0 - ou_decay_ * ou_decay_);
  }
  if (++ou_held_ < kTurbulenceHold) return;
  ou_held_ = 0;
  turb_ = ou_decay_ * turb_ + ou_gain_ * gaussian();
}

namespace {
using Col = Eigen::Array<double, Plant::kStrips, 1>;  // one entry per strip
constexpr double kIdleSpeed_mps = 1e-9;               // a strip this slow carries no load
EIGEN_ALWAYS_INLINE Eigen::Map<Col> as_col(std::array<double, Plant::kStrips>& a) noexcept {
  return Eigen::Map<Col>(a.data());
}

// h / (1 + h) per strip, the implicit-Euler gain of a first-order lag; below h = 0.01 its series
// h (1 - h), exact to h^3, saves a division. The series branch is the rule at 1 kHz (the first state
// always, the second up to |v| = 0.8 m/s), so the division is skipped when no strip needs it.
EIGEN_ALWAYS_INLINE Col implicit_gain(const Col& h) noexcept {
  Col g = h * (1.0 - h);
  if (h.maxCoeff() < 0.01) return g;
  const Col exact = h / (1.0 + h);
  for (int i = 0; i < Plant::kStrips; ++i) g[i] = h[i] < 0.01 ? g[i] : exact[i];
  return g;
}

// Pairwise, in a fixed order (same bits every run): the sums sit on the spin rate's step-to-step
// dependency chain, and a tree of adds has half the latency of adding strip by strip.
EIGEN_ALWAYS_INLINE double strip_sum(const Col& x) noexcept {
  static_assert(Plant::kStrips == 6, "strip_sum adds six strips");
  return ((x[0] + x[1]) + (x[2] + x[3])) + (x[4] + x[5]);
}

// 1 / |v|; idle strips (|v| ~ 0, e.g. at rest: rare) get |v| = 1 here and no load in strip_loads.
EIGEN_ALWAYS_INLINE Col inverse_speed(const Col& speed, bool all_loaded) noexcept {
  if (all_loaded) return 1.0 / speed;
  Col safe = speed;
  for (int i = 0; i < Plant::kStrips; ++i) safe[i] = speed[i] > kIdleSpeed_mps ? safe[i] : 1.0;
  return 1.0 / safe;
}

// C_N and C_T of every strip (the table's own interpolation, vectorised).
struct Coefficients {
  Col normal, tangential;
};
EIGEN_ALWAYS_INLINE Coefficients lookup(const detail::ForceCoefficientTable& table, const Col& sn) noexcept {
  constexpr int kLast = detail::ForceCoefficientTable::kSize - 1;
  const Col x = sn.min(1.0) * double(kLast);  // sn >= 0: a magnitude times 1/|v|
  Col node, n, ns, t, ts;
  for (int i = 0; i < Plant::kStrips; ++i) {
    const int j = std::min(int(x[i]), kLast - 1);
    node[i] = double(j);
    const detail::ForceCoefficientTable::Node& p = table.node(j);
    n[i] = p.normal;
    ns[i] = p.normal_slope;
    t[i] = p.tangential;
    ts[i] = p.tangential_slope;
  }
  const Col f = x - node;
  return {n + f * ns, t + f * ts};
}
}  // namespace

struct Plant::StripVelocity {
  Col vn, vt, speed, speed2;  // v_n (up +), v_t (toward the leading edge), |v|, |v|^2
};

// Loads of one half-span doubled. `w_heave` is the heave velocity; the lag states advance by dt.
Plant::FluidLoads Plant::fluid_loads(double w_heave, double dt, bool advance) noexcept {
  const WingParams& wp = config_.wing_params;
  const int bin = wake_.enabled() ? Wake::bin_of(theta_ - swirl_angle_) : 0;
  wake_.water_velocity(bin, wake_w_);
  double cos_p = 1.0, sin_p = 0.0, w_plate = w_heave;
  if (wp.pitching) {
    cos_p = std::cos(pitch_);
    sin_p = std::sin(pitch_);
    w_plate = w_heave - 0.75 * wp.chord_m * pitchdot_ * cos_p;
  }
  StripArray w_rel;
  as_col(w_rel) = w_plate - as_col(wake_w_);
  if (advance) advance_wake(w_rel, dt);
  FluidLoads f = wp.pitching ? strip_loads<true>(w_rel, cos_p, sin_p) : strip_loads<false>(w_rel, 1.0, 0.0);
  if (advance) wake_.deposit(bin, fz_per_span_, dt);
  return f;
}

// Implicit Euler on the two lag states of every strip: stable for any dt.
void Plant::advance_wake(const StripArray& w_rel, double dt) noexcept {
  const double inv_c = 1.0 / config_.wing_params.chord_m;
  const Col k = 2.0 * (as_col(strips_.speed_mps) + 1e-6) * inv_c * dt;
  const Eigen::Map<const Col> w(w_rel.data());
  auto wake1 = as_col(strips_.wake1);
  auto wake2 = as_col(strips_.wake2);
  wake1 += implicit_gain(k * detail::kWagnerB1) * (w - wake1);
  wake2 += implicit_gain(k * detail::kWagnerB2) * (w - wake2);
}

// All strips at once (struct of arrays: the roots and divisions go two or more to an instruction).
// kPitching = false is the unpitched plate (cos psi = 1, sin psi = 0) with those products dropped.
template <bool kPitching>
Plant::FluidLoads Plant::strip_loads(const StripArray& w_rel, double cos_p, double sin_p) noexcept {
  const WingParams& wp = config_.wing_params;
  const double c = wp.chord_m;
  const double q = 0.5 * config_.water_density_kgpm3 * c;
  const double gust = 1.0 + config_.noise_level * config_.turbulence_rel * turb_ + imposed_gust_;
  const double flap_frac = wp.flap_chord_m > 0.0 ? wp.flap_chord_m / c : 0.0;
  const double a0 = 1.0 - detail::kWagnerA1 - detail::kWagnerA2;
  StripVelocity v;
  const Col U = as_col(strips_.r_m) * (thetadot_ - swirl_);
  const Eigen::Map<const Col> w(w_rel.data());
  const Col wc = a0 * w + detail::kWagnerA1 * as_col(strips_.wake1) + detail::kWagnerA2 * as_col(strips_.wake2);
  v.speed2 = U * U + wc * wc;
  v.speed = v.speed2.sqrt();
  as_col(strips_.speed_mps) = v.speed;
  v.vn = kPitching ? Col(wc * cos_p - U * sin_p) : wc;
  v.vt = kPitching ? Col(U * cos_p + wc * sin_p) : U;
  const bool all_loaded = v.speed.minCoeff() > kIdleSpeed_mps;
  const Col inv_speed = inverse_speed(v.speed, all_loaded);
  const Col sn = v.vn.abs() * inv_speed;
  const Coefficients k = lookup(table_, sn);
  Col dir_n, dir_t;
  for (int i = 0; i < kStrips; ++i) {
    dir_n[i] = sign(v.vn[i]);
    dir_t[i] = sign(v.vt[i]);
  }
  // Pressure forces: normal on the rigid part (the whole chord, or the part ahead of the flap) and
  // chordwise (the leading-edge suction of attached flow, the separated flow's forward tilt).
  const Col qv2 = gust * q * v.speed2;
  const Col n_rigid = (1.0 - flap_frac) * k.normal * qv2;  // magnitude, opposing v_n
  const Col t_press = -dir_t * k.tangential * qv2;         // along the chord, + toward the leading edge
  Col fx = kPitching ? Col(dir_n * n_rigid * sin_p + t_press * cos_p) : t_press;
  Col fz = kPitching ? Col(-dir_n * n_rigid * cos_p + t_press * sin_p) : Col(-dir_n * n_rigid);
  FluidLoads out;
  if (flap_frac > 0.0) add_flaps(v, gust, fx.data(), fz.data(), out.flap_angle_rad);
  // Laminar skin friction of both sides, its boundary layer set by the whole speed |v| (so it
  // damps a small forward speed linearly: the onset, docs/sim.md §3.1), with the low-Re correction
  // (Kuo 1953, Imai 1957), and the blunt edges' pressure drag.
  const Col drag_coeff = drag_sqrt_coeff_ * v.speed.sqrt() + drag_linear_coeff_ + wp.base_drag_coeff * v.vt.abs();
  const Col drag = q * v.vt * drag_coeff;  // along the chord, opposing v_t
  Col thrust_c = as_col(strips_.arm) * fx;
  Col drag_c = kPitching ? Col(as_col(strips_.arm) * drag * cos_p) : Col(as_col(strips_.arm) * drag);
  const Col fz_strip = kPitching ? Col(fz - drag * sin_p) : fz;
  as_col(fz_per_span_) = fz_strip;  // per span: what the wake takes
  Col fz_c = as_col(strips_.span2) * fz_strip;
  Col moment_c = kPitching ? Col(as_col(strips_.span2) * (dir_n * n_rigid * c * (0.25 + 0.25 * sn))) : Col();
  for (int i = 0; !all_loaded && i < kStrips; ++i) {  // adding 0 for an idle strip = skipping it
    if (!(v.speed[i] > kIdleSpeed_mps)) thrust_c[i] = drag_c[i] = fz_c[i] = moment_c[i] = fz_per_span_[i] = 0.0;
  }
  out.thrust_torque_Nm = strip_sum(thrust_c);
  out.drag_torque_Nm = strip_sum(drag_c);
  out.force_z_N = strip_sum(fz_c);
  // The pressure part of the vertical force and the factor that scaled it (gust_force_z_N: the
  // slope a fit's gust filter needs). The pitching wing's force also holds its skin friction's part.
  gust_factor_ = gust;
  pressure_z_N_ = kPitching ? out.force_z_N + strip_sum(Col(as_col(strips_.span2) * drag * sin_p)) : out.force_z_N;
  // Centre of pressure x_cp = c (0.25 + 0.25 sin alpha) behind the leading edge.
  if constexpr (kPitching) out.pitch_moment_Nm = strip_sum(moment_c);
  return out;
}

void Plant::add_flaps(const StripVelocity& v, double gust, double* fx, double* fz, double& flap_angle) noexcept {
  for (int i = 0; i < kStrips; ++i) {
    if (!(v.speed[i] > kIdleSpeed_mps)) continue;  // idle: no load, as in strip_loads
    add_flap(v.vn[i], v.vt[i], v.speed[i], v.speed2[i], gust, fx[i], fz[i], flap_angle);
  }
}

// Rubber trailing edge: a flap hinged behind the rigid part, deflected quasi-statically by its own
// normal load against the hinge stiffness. It feathers (less normal force) and tilts its normal
// force forward, which is thrust in either stroke direction.
void Plant::add_flap(double vn, double vt, double speed, double speed2, double gust, double& fx, double& fz,
                     double& flap_angle) noexcept {
  const WingParams& wp = config_.wing_params;
  const double qf = 0.5 * config_.water_density_kgpm3 * wp.flap_chord_m * gust;
  const double dir = sign(vn);
  double beta = 0.0, nf = 0.0, vnf = vn;
  for (int it = 0; it < 4; ++it) {  // fixed point of beta = N_f(beta) c_f / (2 k_f), contracting
    vnf = vn * std::cos(beta) - dir * vt * std::sin(beta);
    nf = qf * table_.normal_at(std::abs(vnf) / speed) * speed2;
    beta = std::min(nf * wp.flap_chord_m / (2.0 * wp.flap_stiffness_Nmprad_per_m), wp.flap_max_deflection_rad);
  }
  if (sign(vnf) != dir) nf = 0.0;  // fully feathered past the flow: no load
  fx += nf * std::sin(beta);
  fz += -dir * nf * std::cos(beta);
  flap_angle = dir * beta;
}

// The tank's water turns as one body (its slowest mode): it takes the reaction of the fluid torque
// on the wing and spins down through its Ekman layers.
void Plant::advance_swirl(const FluidLoads& f, double dt) noexcept {
  if (!(inv_spin_down_ > 0.0) || !(inv_swirl_inertia_ > 0.0)) return;
  const double on_water = -(f.thrust_torque_Nm - f.drag_torque_Nm);
  swirl_ += dt * (on_water * inv_swirl_inertia_ - swirl_ * inv_spin_down_);
  swirl_angle_ += dt * swirl_;
}

void Plant::advance_rotation(const FluidLoads& f, double dt) noexcept {
  const double fluid = f.thrust_torque_Nm - f.drag_torque_Nm;
  const double inv_i = inv_yaw_inertia_;
  if (dt != rot_dt_) {  // the step is fixed in practice: these are taken once
    rot_dt_ = dt;
    rot_den_ = 1.0 / (1.0 + dt * config_.bearing_viscous_Nmsprad * inv_i);
    rot_coulomb_ = dt * config_.slip_ring_friction_Nm * inv_i;
  }
  // Viscous bearing term implicitly; the slip ring's Coulomb friction stops the shaft, never reverses it.
  double rate = (thetadot_ + dt * fluid * inv_i) * rot_den_;
  const double coulomb = rot_coulomb_;
  if (std::abs(rate) <= coulomb) {
    rate = 0.0;
  } else {
    rate -= sign(rate) * coulomb;
  }
  friction_torque_ =
      config_.slip_ring_friction_Nm * (rate != 0.0 ? 1.0 : 0.0) + config_.bearing_viscous_Nmsprad * std::abs(rate);
  theta_ += 0.5 * (thetadot_ + rate) * dt;
  thetadot_ = rate;
}

void Plant::advance_pitch(const FluidLoads& f, double zddot, double dt) noexcept {
  const WingParams& wp = config_.wing_params;
  if (!wp.pitching) return;
  // Heave acceleration swings the plates (mass and added mass at half chord) about their leading edges.
  const double cos_p = std::cos(pitch_);
  const double inertial = pitch_mass_kg_ * 0.5 * wp.chord_m * zddot * cos_p;
  const double torque = f.pitch_moment_Nm + inertial - wp.pitch_stiffness_Nmprad * pitch_;
  // Semi-implicit Euler with the damper implicit.
  const double inv_i = 1.0 / pitch_inertia_;
  const double rate_before = pitchdot_;
  pitchdot_ = (pitchdot_ + dt * torque * inv_i) / (1.0 + dt * wp.pitch_damping_Nmsprad * inv_i);
  // The reciprocal of `inertial`: swinging the plates takes a vertical force from the rod (and the
  // water's added mass), so the load cell sees the energy that goes into the pitch motion.
  const double pitch_accel = (pitchdot_ - rate_before) / dt;
  pitch_drop_mps2_ = 0.5 * wp.chord_m * (pitch_accel * cos_p - pitchdot_ * pitchdot_ * std::sin(pitch_));
  pitch_ += dt * pitchdot_;
  if (std::abs(pitch_) > wp.pitch_max_rad) {  // the mechanical stop: inelastic
    pitch_ = sign(pitch_) * wp.pitch_max_rad;
    pitchdot_ = 0.0;
  }
}

void Plant::step_prescribed(const heave::Waveform::State& zs, double dt_s) noexcept {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  const double R = config_.yoke_radius_m;
  const bool finite = std::isfinite(zs.z_m) && std::isfinite(zs.zdot_mps) && std::isfinite(zs.zddot_mps2);
  const double z_new = finite ? clamp(zs.z_m, -R, R) : z_;
  const double zd_new = finite ? zs.zdot_mps : 0.0;
  const double zdd_new = finite ? zs.zddot_mps2 : 0.0;
  FluidLoads f;
  // Heave velocity and acceleration interpolated across substeps (a = k / n of the way).
  const auto substep = [&](double a, double h) {
    const double zd = zdot_ + a * (zd_new - zdot_);
    const double zdd = zddot_ + a * (zdd_new - zddot_);
    advance_turbulence(h);
    f = fluid_loads(zd, h, true);
    advance_rotation(f, h);
    advance_swirl(f, h);
    advance_pitch(f, zdd, h);
  };
  if (!config_.wing_params.pitching) {
    substep(1.0, dt_s);  // one substep, with the constants folded
  } else {
    constexpr int n = 4;
    for (int k = 1; k <= n; ++k) substep(double(k) / double(n), dt_s / double(n));
  }
  z_ = z_new;
  crank_from_z_ = true;  // phi and phi-dot follow from z on demand (settle_crank): an asin per step saved
  motor_torque_ = 0.0;
  finish_step(f, zd_new, zdd_new, dt_s);
}

Plant::Crank Plant::crank_from_z() const noexcept {
  const double R = config_.yoke_radius_m;
  const double zr = z_ / R;
  const double cphi = std::sqrt(1.0 - zr * zr);  // cos(asin(z/R)) without the cos
  return {std::asin(zr), cphi > 1e-6 ? zdot_ / (R * cphi) : 0.0};
}

void Plant::settle_crank() noexcept {
  if (!crank_from_z_) return;
  const Crank c = crank_from_z();
  phi_ = c.angle_rad;
  phidot_ = c.rate_radps;
  crank_from_z_ = false;
}

Truth Plant::truth() const noexcept {
  Truth t = truth_;
  if (crank_from_z_) {
    const Crank c = crank_from_z();
    t.crank_angle_rad = c.angle_rad;
    t.crank_rate_radps = c.rate_radps;
  }
  return t;
}

void Plant::kick(double rate_radps) noexcept {
  if (std::isfinite(rate_radps)) thetadot_ += rate_radps;
}

}  // namespace heave::sim
