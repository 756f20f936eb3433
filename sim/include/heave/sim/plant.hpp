// The plant: motor + 22:1 gearbox + scotch yoke + carriage, load cell, the wing spinning freely
// about the vertical shaft, per-span-strip quasi-steady lift and drag (attached and separated
// regimes) with added mass and a two-state (Wagner/Jones) lag, the wing's own wake met again on
// later revolutions, the tank's swirl, for the rigid, rubber-edged and passive-pitching wings.
// docs/sim.md has the equations and where every default comes from.
//
// Steps are fixed (the 1 kHz tick; substeps inside), noexcept and allocation-free. Every random
// draw comes from the plant's own seeded generator: same config and seed, same bits.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

#include "heave/common/waveform.hpp"
#include "heave/sim/detail/hydrodynamics.hpp"
#include "heave/sim/detail/tank_wake.hpp"
#include "heave/sim/rig_parameters.hpp"

namespace heave::sim {

enum class Wing { Rigid, Rubber, Pitching };
std::optional<Wing> parse_wing(std::string_view name);  // "rigid", "rubber", "pitching"
std::string_view wing_name(Wing wing);

// Geometry and hydrodynamic constants of one wing. The initialisers are the rigid plate's; each
// wing's values come from its plant file (sim/plants/*.toml): WingParams::defaults(), for_wing().
struct WingParams {
  double span_m = rig::kRigidSpan_m;        // tip to tip; the shaft is at mid-span
  double chord_m = rig::kRigidChord_m;      // total chord (rigid part + flap) [m]
  double hub_radius_m = 0.02;               // inner edge of the wetted span (mount) [m]
  double mass_kg = rig::kRigidWingMass_kg;  // moves with the load cell (its inertial force is measured)
  double yaw_inertia_kgm2 = 0.0;            // about the shaft, incl. mount; 0 = from mass and span
  double base_drag_coeff = 0.03;            // C_D0 edgewise (blunt edges) [-]
  double added_mass_coeff = 1.0;            // C_m: fraction of the potential-flow rho pi c^2 / 4 [-]
  // Rubber trailing edge (0 chord = none): a flap hinged at the rigid part's trailing edge.
  double flap_chord_m = 0.0;
  double flap_stiffness_Nmprad_per_m = 0.0;  // hinge stiffness per span [N m/rad/m]
  double flap_max_deflection_rad = 0.0;
  // Passive pitching: the plate pitches about its leading edge on a torsional spring.
  bool pitching = false;
  double pitch_stiffness_Nmprad = 0.0;  // whole wing (both plates, geared together)
  double pitch_damping_Nmsprad = 0.0;
  double pitch_plate_inertia_kgm2 = 0.0;  // structural, about the leading edges (both plates)
  double pitch_max_rad = 0.0;             // mechanical stops

  static WingParams defaults(Wing wing) noexcept;  // shipped_plant(wing).wing_params
};

struct PlantConfig {
  Wing wing = Wing::Rigid;
  WingParams wing_params{};  // the rigid plate
  std::uint64_t seed = 1;
  double noise_level = 1.0;              // scales turbulence and sensor noise; 0 = noise-free
  double initial_crank_angle_rad = 0.0;  // phi at t = 0 (z = R sin phi)
  double initial_wing_rate_radps = 0.0;  // wing spin at t = 0

  // Fluid.
  double water_density_kgpm3 = rig::kWaterDensity_kgpm3;
  double kinematic_viscosity_m2ps = rig::kWaterViscosity_m2ps;

  // Quasi-steady force coefficients of the plate (docs/sim.md §3.1).
  double attached_lift_slope_prad = 2.0 * 3.14159265358979323846;  // thin-aerofoil lift slope [1/rad]
  double separated_lift_coeff = 1.2;                               // A of C_L = A sin 2a [-]
  double separated_drag_coeff = 1.0;                               // C of C_D = 2 C sin^2 a [-]
  double stall_angle_rad = 0.0;     // attached below, separated above; 0 = separated at every angle
  double stall_width_rad = 0.0524;  // width of the regime blend (3°)

  // The wing's own wake and the tank's swirl (docs/sim.md §3.3).
  double wake_mixing_height_m = 0.15;  // water column that takes a strip's vertical momentum
  double wake_decay_s = 2.0;           // e-folding age of the wake; 0 = no wake
  double tank_radius_m = 0.457;        // 36" Chem-Tainer
  double tank_water_depth_m = 0.5;
  double tank_spin_down_s = 600.0;  // solid-body swirl's decay; 0 = no swirl

  // Drive train (closed loop only).
  double yoke_radius_m = rig_spec::kYokeRadius_m;
  double gear_ratio = rig::kGearRatio;
  double motor_stall_torque_Nm = rig::kMotorStallTorque_Nm;
  double motor_no_load_speed_radps = rig::kMotorNoLoadSpeed_radps;
  double motor_torque_constant_NmpA = rig::kMotorTorqueConstant_NmpA;
  double drive_current_limit_A = rig::kDriveCurrentLimit_A;
  double motor_inertia_kgm2 = 1.5e-4;  // rotor + encoder, motor side
  double gearbox_efficiency = 0.9;
  double crank_viscous_Nmsprad = 0.05;  // gearbox + yoke, output side
  double carriage_mass_kg = 2.0;        // counterbalanced: its weight is not a load

  // Wing rotation about the vertical shaft: ball bearings (viscous) + slip ring (Coulomb).
  double bearing_viscous_Nmsprad = 2.0e-4;
  double slip_ring_friction_Nm = 1.2e-3;

  // Turbulence: relative fluctuation of the fluid forces, Ornstein-Uhlenbeck in time.
  double turbulence_rel = 0.079;  // calibrated: docs/sim.md §3.4 (the Fig. 5-3 transient)
  double turbulence_corr_s = 0.25;

  // Sensors.
  double load_cell_counts_per_N = rig_spec::kLoadCellCountsPerN;
  std::int32_t load_cell_offset_counts = rig_spec::kLoadCellOffsetCounts;
  double load_cell_noise_N = 0.02;  // rms, at noise_level 1
  double load_cell_range_N = rig_spec::kLoadCellRange_N;
  std::int32_t linear_encoder_zero_counts = rig_spec::kLinearEncoderZeroCounts;
  double rotary_index_angle_rad = 0.3;  // where the encoder's index pulse sits

  static PlantConfig for_wing(Wing wing) noexcept;  // shipped_plant(wing): the wing's built-in plant file
};

// Raw device readings, as the devices would put them on the bus.
struct Sensors {
  std::int32_t linear_counts = 0;  // 1 µm/count, incremental, arbitrary zero (not centred)
  std::int32_t rotary_counts = 0;  // accumulated, 5000 counts/rev
  bool rotary_index_seen = false;  // index passed since the previous sense()
  std::int32_t load_cell_raw = 0;  // ADC counts: offset + gain * force (+ noise, quantised)
  bool load_cell_over_range = false;
  double drive_current_A = 0.0;  // motor current
};

// The plant's true state and signals (for tests, rewards from truth, and logs).
struct Truth {
  double t_s = 0.0;
  double z_m = 0.0, zdot_mps = 0.0, zddot_mps2 = 0.0;
  double crank_angle_rad = 0.0, crank_rate_radps = 0.0;
  double wing_angle_rad = 0.0, wing_rate_radps = 0.0;
  double forward_speed_mps = 0.0;   // wing rate * reference radius
  double fluid_force_z_N = 0.0;     // vertical force of the water on the wing (up +)
  double load_cell_force_N = 0.0;   // force the rod applies to the wing (up +) = m_w z'' - fluid_z
  double thrust_torque_Nm = 0.0;    // fluid torque about the shaft without the edgewise drag
  double drag_torque_Nm = 0.0;      // edgewise drag torque, signed like the rotation (net = thrust - drag)
  double friction_torque_Nm = 0.0;  // bearing + slip ring (>= 0, opposing rotation)
  double motor_torque_Nm = 0.0;     // applied at the motor shaft after the torque-speed envelope
  double pitch_angle_rad = 0.0;     // pitching wing only
  double flap_angle_rad = 0.0;      // rubber wing only (outer strip)
  double reynolds = 0.0;            // chord Re at the middle of the wetted half-span
  double swirl_radps = 0.0;         // the tank water's solid-body rotation (+ = with the wing)
};

class Plant {
 public:
  static constexpr int kMaxStrips = 8;  // per half-span (the halves are mirror images)
  static constexpr int kStrips = 6;     // strips in use per half-span (docs/sim.md §3)

  explicit Plant(const PlantConfig& config) noexcept;

  // Closed loop: motor-shaft torque [N m] (clamped by the motor's torque-speed line and the drive's
  // current limit; non-finite counts as 0), for dt_s (normally 1 ms).
  void step_torque(double motor_torque_Nm, double dt_s) noexcept;
  // Prescribed: z, z-dot, z-ddot imposed exactly at the end of the step (|z| clipped to the yoke).
  void step_prescribed(const heave::Waveform::State& z, double dt_s) noexcept;

  Sensors sense() noexcept;  // draws sensor noise: not const
  Truth truth() const noexcept;
  // The three signals the reward integrates (RewardIntegrator::add), without truth()'s crank angle (an asin
  // per call when z is prescribed): for loops that integrate every tick.
  struct RewardSignals {
    double forward_speed_mps, load_cell_force_N, zdot_mps;
  };
  RewardSignals reward_signals() const noexcept {
    return {truth_.forward_speed_mps, truth_.load_cell_force_N, truth_.zdot_mps};
  }
  void kick(double rate_radps) noexcept;  // adds to the wing's spin rate
  // A fit's estimate of the turbulence (docs/sysid.md §1): a relative change of the pressure loads
  // from the next step on, added to the plant's own turbulence factor (non-finite counts as 0).
  void impose_gust(double relative) noexcept { imposed_gust_ = std::isfinite(relative) ? relative : 0.0; }
  // The last step's vertical pressure force per unit of relative gust [N]: d(fluid_force_z_N)/d(gust)
  // within the step (exact for the rigid plate, whose pressure loads are linear in the factor).
  double gust_force_z_N() const noexcept { return gust_factor_ != 0.0 ? pressure_z_N_ / gust_factor_ : 0.0; }
  // Chord Reynolds number at the middle of the wetted half-span for a speed at the reference radius.
  double reynolds(double speed_at_reference_mps) const noexcept {
    return std::abs(speed_at_reference_mps) * reynolds_per_mps_;
  }
  const PlantConfig& config() const noexcept { return config_; }
  double heaving_mass_kg() const noexcept { return config_.wing_params.mass_kg + added_mass_kg_; }  // plate + added

 private:
  // Struct of arrays, one entry per strip, so the strip loop runs on whole vectors.
  using StripArray = std::array<double, kStrips>;
  struct Strips {
    StripArray r_m{};
    StripArray arm{};             // 2 r dr: torque arm of both halves
    StripArray span2{};           // 2 dr: both halves
    StripArray wake1{}, wake2{};  // Wagner lag states of the circulatory normal velocity
    StripArray speed_mps{};       // |v| of the previous evaluation (sets the wake's time scale)
  };
  struct StripVelocity;  // per-strip v_n, v_t, |v| of one evaluation (plant.cpp)
  using Wake = detail::TankWake<kStrips>;
  struct FluidLoads {
    double force_z_N = 0.0;  // circulatory, suction and drag parts (added mass separate)
    double thrust_torque_Nm = 0.0, drag_torque_Nm = 0.0, pitch_moment_Nm = 0.0;
    double flap_angle_rad = 0.0;
  };

  FluidLoads fluid_loads(double w_heave, double dt, bool advance_wake) noexcept;
  void advance_wake(const StripArray& w_rel, double dt) noexcept;
  void advance_swirl(const FluidLoads& f, double dt) noexcept;
  template <bool kPitching>
  FluidLoads strip_loads(const StripArray& w_rel, double cos_p, double sin_p) noexcept;
  void add_flaps(const StripVelocity& v, double gust, double* fx, double* fz, double& flap_angle) noexcept;
  void add_flap(double vn, double vt, double speed, double speed2, double gust, double& fx, double& fz,
                double& flap_angle) noexcept;
  void advance_rotation(const FluidLoads& f, double dt) noexcept;
  void advance_pitch(const FluidLoads& f, double zddot, double dt) noexcept;
  void advance_turbulence(double dt) noexcept;
  void finish_step(const FluidLoads& f, double zdot, double zddot, double dt) noexcept;
  double motor_envelope(double command_Nm) const noexcept;
  struct Crank {
    double angle_rad, rate_radps;
  };
  Crank crank_from_z() const noexcept;  // phi = asin(z / R) and phi-dot from z-dot
  void settle_crank() noexcept;         // phi_, phidot_ from z once prescribed steps left them stale
  double gaussian() noexcept;
  double next_uniform() noexcept;

  PlantConfig config_;
  Strips strips_{};
  detail::ForceCoefficientTable table_;  // from the config's coefficients (8 kB)
  Wake wake_;                            // 3 kB of bins
  StripArray wake_w_{};                  // water velocity met this step
  StripArray fz_per_span_{};             // each strip's vertical load this step
  double added_mass_kg_ = 0.0;           // rho pi c^2 / 4 over the wetted span
  double yaw_inertia_ = 0.0;
  double inv_yaw_inertia_ = 0.0;
  double rot_dt_ = -1.0, rot_den_ = 1.0, rot_coulomb_ = 0.0;  // advance_rotation's per-dt constants
  double pitch_inertia_ = 0.0;                                // plates + added inertia about the leading edges
  double drag_sqrt_coeff_ = 0.0;                              // 2 * 1.328 sqrt(nu / c): skin friction of both sides
  double drag_linear_coeff_ = 0.0;                            // 2 * 2.326 nu / c: its low-Re correction
  double reynolds_per_mps_ = 0.0;                             // c / nu
  // 1 / (the tank water's solid-body inertia [kg m^2]) and 1 / its spin-down time (0 = no swirl).
  double inv_swirl_inertia_ = 0.0, inv_spin_down_ = 0.0;
  // State.
  double t_ = 0.0;
  double phi_ = 0.0, phidot_ = 0.0;
  bool crank_from_z_ = false;  // prescribed steps: phi_, phidot_ stale, z_ and zdot_ rule
  double z_ = 0.0, zdot_ = 0.0, zddot_ = 0.0;
  double theta_ = 0.0, thetadot_ = 0.0;
  double pitch_ = 0.0, pitchdot_ = 0.0;
  double pitch_mass_kg_ = 0.0;    // plates + added mass, at mid-chord (pitching wing)
  double pitch_drop_mps2_ = 0.0;  // (c/2)(psi'' cos psi - psi'^2 sin psi): mid-chord's fall relative to the LE
  double motor_torque_ = 0.0, friction_torque_ = 0.0;
  double swirl_ = 0.0, swirl_angle_ = 0.0;         // the water's rotation rate and angle
  double turb_ = 0.0;                              // OU state, unit variance
  double imposed_gust_ = 0.0;                      // impose_gust's relative change of the pressure loads
  double pressure_z_N_ = 0.0, gust_factor_ = 1.0;  // the last step's vertical pressure force and its factor
  static constexpr int kTurbulenceHold = 4;        // steps between the turbulence's draws
  double ou_dt_ = -1.0, ou_decay_ = 0.0, ou_gain_ = 0.0;
  int ou_held_ = kTurbulenceHold - 1;  // the first step draws
  std::array<std::uint64_t, 4> rng_{};
  bool has_spare_ = false;
  double spare_ = 0.0;
  double last_index_revs_ = 0.0;
  Truth truth_{};
};

}  // namespace heave::sim
