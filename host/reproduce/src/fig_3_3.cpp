// Fig. 3-3 (thesis §3.2): the large rigid wing, not heaving, spun and left to slow down in water
// and in air. Both start at the speed learning converges to (here: the triangle's steady speed on
// the noise-free plant); water is the plant as shipped, air the same plant with air's density and
// viscosity. The deceleration over the first kDecelWindow_s gives the loss torque (same inertia).
#include "heave/common/rig_spec.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/sim/prescribed_run.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

constexpr double kAirDensity_kgpm3 = 1.2, kAirViscosity_m2ps = 1.5e-5;
constexpr int kSpinUpFlaps = 25;  // triangle flaps to the converged speed
constexpr double kFullDuration_s = 60.0, kQuickDuration_s = 20.0;
constexpr double kSample_s = 0.05, kDecelWindow_s = 0.2, kTick_s = 1e-3;

// Criterion (fixed before the run). Thesis: "at the speeds achieved at the convergence of the
// learning, the frictional forces in water were over six times that seen in air." Reproduced: the
// water/air ratio of initial deceleration exceeds kThesisRatio. Partly: above kPartlyRatio (fluid
// losses still dominate). Else not reproduced.
constexpr double kThesisRatio = 6.0, kPartlyRatio = 2.0;

std::vector<double> spin_down(sim::Plant& plant, double duration_s) {
  std::vector<double> rate = {plant.truth().wing_rate_radps};
  const int per_sample = static_cast<int>(kSample_s / kTick_s + 0.5);
  for (double t = 0.0; t < duration_s - 1e-9; t += kSample_s) {
    for (int k = 0; k < per_sample; ++k) plant.step_prescribed({0.0, 0.0, 0.0}, kTick_s);
    rate.push_back(plant.truth().wing_rate_radps);
  }
  return rate;
}

}  // namespace

FigureResult fig_3_3(const FigureContext& ctx) {
  const double duration_s = ctx.size == Size::Full ? kFullDuration_s : kQuickDuration_s;
  sim::PlantConfig water = sim::PlantConfig::for_wing(sim::Wing::Rigid);
  water.noise_level = 0.0;
  sim::PrescribedRunner run(water, 0.5);
  const Waveform tri =
      Waveform::from_preset(Preset::Triangle, rig_spec::kNominalPeriod_s, rig_spec::kNominalAmplitude_m);
  for (int i = 0; i < kSpinUpFlaps; ++i) run.run_flap(tri);
  const double start_radps = run.plant().truth().wing_rate_radps;
  const std::vector<double> in_water = spin_down(run.plant(), duration_s);
  sim::PlantConfig air = water;
  air.water_density_kgpm3 = kAirDensity_kgpm3;
  air.kinematic_viscosity_m2ps = kAirViscosity_m2ps;
  air.initial_wing_rate_radps = start_radps;
  sim::Plant air_plant(air);
  const std::vector<double> in_air = spin_down(air_plant, duration_s);
  const auto window = static_cast<std::size_t>(kDecelWindow_s / kSample_s + 0.5);
  const double decel_water = (in_water[0] - in_water[window]) / kDecelWindow_s;
  const double decel_air = (in_air[0] - in_air[window]) / kDecelWindow_s;
  const double ratio = decel_air > 0.0 ? decel_water / decel_air : INFINITY;
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < in_water.size(); ++i) rows.push_back({kSample_s * double(i), in_water[i], in_air[i]});
  FigureResult r;
  write_csv(ctx.out_dir / "3-3.csv", {"t_s", "water_radps", "air_radps"}, rows);
  r.files.push_back(ctx.out_dir / "3-3.csv");
  r.files.push_back(plot_png(ctx.out_dir, "3-3",
                             "set xlabel 'time [s]'\nset ylabel 'angular velocity [rad/s]'\nplot '3-3.csv' every ::1 "
                             "using 1:2 with lines lw 2 title 'water', '' every ::1 using 1:3 with lines lw 2 title "
                             "'air'"));
  r.thesis =
      "The foil, not heaving, spun by hand in air and in water: “the quick deceleration of the wing in water as "
      "compared to air indicates that fluid viscous losses are much greater than bearing losses. At the speeds "
      "achieved at the convergence of the learning, the frictional forces in water were over six times that seen in "
      "air” (Fig. 3-3).";
  r.criterion = format(
      "reproduced if the water/air ratio of the initial deceleration (first %.1f s, same speed, same inertia) exceeds "
      "%.0f; partly if it exceeds %.0f.",
      kDecelWindow_s, kThesisRatio, kPartlyRatio);
  r.size_note = format("one spin-down of %.0f s in each medium from %.2f rad/s, sampled every %.2f s.", duration_s,
                       start_radps, kSample_s);
  r.ours = format(
      "From %.2f rad/s (the triangle's steady speed): deceleration %.3f rad/s² in water, %.4f rad/s² in "
      "air, ratio %.1f; after %.0f s the water spin is %.2f rad/s, the air spin %.2f rad/s.",
      start_radps, decel_water, decel_air, ratio, duration_s, in_water.back(), in_air.back());
  r.verdict = ratio > kThesisRatio   ? Verdict::Reproduced
              : ratio > kPartlyRatio ? Verdict::Partly
                                     : Verdict::NotReproduced;
  r.key_ours = format("water/air loss ratio %.1f", ratio);
  r.key_thesis = "> 6";
  r.numbers = {{"ratio", ratio}, {"start_radps", start_radps}, {"decel_water", decel_water}, {"decel_air", decel_air}};
  return r;
}

}  // namespace heave::reproduce::detail
