// The rig's facts that the plant, the firmware and the host must agree on (thesis ch. 3): one
// definition, used by the simulator's devices, the simulated rig's configuration and the host's
// nominal run. firmware/config/rig.toml repeats the calibration for a real rig; a test checks it
// against these values (test/firmware/core/config_test.cpp). docs/sim.md says where each value
// comes from. SI units throughout.
#pragma once

#include <cstdint>

namespace heave::rig_spec {

constexpr double kTick_s = 1.0e-3;  // control tick and plant step [s]

// Scotch yoke: z = R sin(phi), so the full stroke is 2R. Matches WaveformLimits::max_amplitude_m.
constexpr double kYokeRadius_m = 0.0635;  // 2.5" crank: the policy limit (0.05 m) stays off the yoke's ends
constexpr double kStroke_m = 2.0 * kYokeRadius_m;
constexpr double kNominalAmplitude_m = 0.05;  // peak |z| of the nominal run: thesis eq. 3.1 implies ~0.6 m/s peaks [m]
constexpr double kNominalPeriod_s = 1.0;      // rigid and rubber wings (thesis §5.1.1) [s]
constexpr double kPitchingPeriod_s = 2.0;     // pitching wing (thesis §5.1.1) [s]

// Load cell (Honeywell Model 41, 50 lb) behind a 24-bit ADC: raw = offset + gain * F.
constexpr double kLoadCellCountsPerN = 20000.0;         // [counts/N]
constexpr std::int32_t kLoadCellOffsetCounts = 151237;  // raw reading at zero force (tare it) [counts]
constexpr double kLoadCellRange_N = 222.0;              // 50 lbf rating: over-range beyond [N]

// Linear encoder (RGH41T, 1 µm/count, incremental): counts at z = 0 are arbitrary, not centred.
constexpr double kLinearEncoderCountM = 1.0e-6;
constexpr std::int32_t kLinearEncoderZeroCounts = 73412;  // default counts at z = 0 (config may change it)
// Rotary encoder (EM-1-1250, x4 quadrature) on the wing shaft.
constexpr int kRotaryCountsPerRev = 5000;

// x = wing angle * reference radius (reward numerator and Reynolds number): the middle of each
// half-span of the rigid wing (0.36 m / 2), near where the strips' mean forward speed is.
constexpr double kReferenceRadius_m = 0.18;

// The m of reward eq. 3.3: one fixed scale for every wing so rewards compare. It is the rigid
// wing's mass, 4500 kg/m^3 titanium of 0.72 m x 0.05 m x 1/8" (the plant checks it against its
// wing geometry, sim/include/heave/sim/rig_parameters.hpp).
constexpr double kRewardMass_kg = 4500.0 * 0.72 * 0.05 * 0.003175;  // 0.514 kg

}  // namespace heave::rig_spec
