// The plant's own rig constants (motor, gearbox, the rigid wing's geometry, water); the ones the
// firmware and the host share with it are in heave/common/rig_spec.hpp. docs/sim.md says where each
// value comes from. SI units throughout.
#pragma once

#include <numbers>

#include "heave/common/rig_spec.hpp"

namespace heave::sim::rig {

// ElectroCraft motor: stall 200 oz-in, 3000 rpm no load, linear torque-speed line; 22:1 gearbox.
constexpr double kMotorStallTorque_Nm = 200.0 * 0.0070615518;                       // 1.412 N m
constexpr double kMotorNoLoadSpeed_radps = 3000.0 * 2.0 * std::numbers::pi / 60.0;  // 314 rad/s
constexpr double kMotorTorqueConstant_NmpA = 48.0 / kMotorNoLoadSpeed_radps;        // K_t = K_e [N m/A]
constexpr double kGearRatio = 22.0;
constexpr double kDriveCurrentLimit_A = 12.0;  // BE12A6 peak current [A]

// Rigid wing: 72 cm x 5 cm x 1/8" titanium (4500 kg/m^3), rotating about its centre.
constexpr double kRigidSpan_m = 0.72;
constexpr double kRigidChord_m = 0.05;
constexpr double kRigidThickness_m = 0.003175;
constexpr double kTitaniumDensity_kgpm3 = 4500.0;
constexpr double kRigidWingMass_kg =
    kTitaniumDensity_kgpm3 * kRigidSpan_m * kRigidChord_m * kRigidThickness_m;  // 0.514 kg
static_assert(kRigidWingMass_kg == rig_spec::kRewardMass_kg, "the reward's m is the rigid wing's mass");

constexpr double kWaterDensity_kgpm3 = 998.0;
constexpr double kWaterViscosity_m2ps = 1.0e-6;  // kinematic, 20 °C

}  // namespace heave::sim::rig
