// Per-wing defaults and the config helpers. docs/sim.md gives the source of every number.
#include <cmath>
#include <string_view>

#include "heave/sim/plant.hpp"

namespace heave::sim {

std::optional<Wing> parse_wing(std::string_view name) {
  if (name == "rigid") return Wing::Rigid;
  if (name == "rubber") return Wing::Rubber;
  if (name == "pitching") return Wing::Pitching;
  return std::nullopt;
}

std::string_view wing_name(Wing wing) {
  switch (wing) {
    case Wing::Rigid:
      return "rigid";
    case Wing::Rubber:
      return "rubber";
    case Wing::Pitching:
      return "pitching";
  }
  return "rigid";
}

WingParams WingParams::defaults(Wing wing) noexcept {
  WingParams p;
  constexpr double kInch_m = 0.0254;
  switch (wing) {
    case Wing::Rigid:
      // 72 cm x 5 cm x 1/8" titanium; blunt 1/8" edges on a 5 cm chord (t/c = 0.064).
      p.suction_efficiency = 0.12;
      p.base_drag_coeff = 0.03;
      break;
    case Wing::Rubber:
      // 1.5" aluminium leading section + 1.5" rubber trailing edge on the same span.
      p.chord_m = 3.0 * kInch_m;
      p.flap_chord_m = 1.5 * kInch_m;
      p.mass_kg = 2700.0 * p.span_m * 1.5 * kInch_m * 0.125 * kInch_m + 1100.0 * p.span_m * 1.5 * kInch_m * 0.003;
      p.suction_efficiency = 0.36;  // the compliant edge keeps the flow attached longer
      p.base_drag_coeff = 0.02;     // the rubber edge tapers: less base drag than a blunt plate
      p.flap_stiffness_Nmprad_per_m = 0.04;
      p.flap_max_deflection_rad = 0.7;
      break;
    case Wing::Pitching:
      // Two 3" plastic plates pitching about their leading edges, geared together, on a spring.
      p.chord_m = 3.0 * kInch_m;
      p.mass_kg = 1190.0 * p.span_m * 3.0 * kInch_m * 0.125 * kInch_m + 0.10;
      p.suction_efficiency = 0.20;
      p.base_drag_coeff = 0.03;
      p.pitching = true;
      p.pitch_stiffness_Nmprad = 0.12;
      p.pitch_damping_Nmsprad = 0.02;  // three miter gears and their bushings, in water (calibrated: docs/sim.md §3)
      p.pitch_plate_inertia_kgm2 = 1190.0 * p.span_m * 0.125 * kInch_m * std::pow(3.0 * kInch_m, 3) / 3.0;
      p.pitch_max_rad = 1.0;
      break;
  }
  return p;
}

PlantConfig PlantConfig::for_wing(Wing wing) noexcept {
  PlantConfig c;
  c.wing = wing;
  c.wing_params = WingParams::defaults(wing);
  return c;
}

}  // namespace heave::sim
