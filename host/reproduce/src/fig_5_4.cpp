// Fig. 5-4 (thesis §5.2, from Vandenberghe et al.): forward speed against flapping frequency for a
// sine wave, non-dimensionalised: the flapping Reynolds number Re_f = f A c / ν against the forward
// Reynolds number Re = U c / ν (U at the reference radius, c the chord). The plant is noise-free,
// z prescribed (sim::run_prescribed), each point the mean of 3 flaps after 60 s + 20 flaps.
#include "heave/common/rig_spec.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"
#include "heave/sim/prescribed_run.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

const std::vector<double> kFullFrequencies_hz = {0.33, 0.5, 0.67, 0.8, 1.0, 1.25, 1.5, 1.75, 2.0};
const std::vector<double> kQuickFrequencies_hz = {0.33, 0.67, 1.0, 1.5, 2.0};
constexpr double kSettle_s = 60.0;
constexpr double kOnsetSpeed_mps = 1e-3;  // below: the plate did not start (not part of the fit)

// Criterion (fixed before the run). Thesis: "linear growth of forward speed with flapping
// frequency". Reproduced: above onset, a straight line fits Re against Re_f with R² ≥ kR2 and a
// positive slope. Partly: R² ≥ kPartlyR2 with a positive slope. Else not reproduced.
constexpr double kR2 = 0.98, kPartlyR2 = 0.9;

}  // namespace

FigureResult fig_5_4(const FigureContext& ctx) {
  const auto& freqs = ctx.size == Size::Full ? kFullFrequencies_hz : kQuickFrequencies_hz;
  sim::PlantConfig c = sim::PlantConfig::for_wing(sim::Wing::Rigid);
  c.noise_level = 0.0;
  const double amplitude_m = rig_spec::kNominalAmplitude_m, chord_m = c.wing_params.chord_m;
  const double nu = c.kinematic_viscosity_m2ps;
  std::vector<double> speed(freqs.size());
  parallel_for(freqs.size(), ctx.jobs, [&](std::size_t i) {
    const Waveform w = Waveform::from_preset(Preset::Sine, 1.0 / freqs[i], amplitude_m);
    const auto recs = sim::run_prescribed(c, w, {3, int(kSettle_s * freqs[i]) + 20, 0.5});
    double u = 0.0;
    for (const auto& rec : recs) u += rec.mean_speed_mps / double(recs.size());
    speed[i] = u;
  });
  std::vector<double> ref, reu;
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < freqs.size(); ++i) {
    const double x = freqs[i] * amplitude_m * chord_m / nu, y = speed[i] * chord_m / nu;
    rows.push_back({freqs[i], speed[i], x, y});
    if (speed[i] > kOnsetSpeed_mps) {
      ref.push_back(x);
      reu.push_back(y);
    }
  }
  const LineFit fit = ref.size() >= 3 ? fit_line(ref, reu) : LineFit{};
  FigureResult r;
  write_csv(ctx.out_dir / "5-4.csv", {"frequency_hz", "speed_mps", "re_flapping", "re_forward"}, rows);
  r.files.push_back(ctx.out_dir / "5-4.csv");
  r.files.push_back(plot_png(
      ctx.out_dir, "5-4",
      format("set xlabel 'Re_f = f A c / nu'\nset ylabel 'Re = U c / nu'\nset key top left\nf(x) = %.9g + %.9g * x\n"
             "plot '5-4.csv' every ::1 using 3:4 with points pt 7 ps 1.5 title 'plant, sine', f(x) lw 2 dt 2 title "
             "'line fit above onset (R^2 = %.4f)'",
             fit.intercept, fit.slope, fit.r2)));
  r.thesis =
      "“Linear growth of forward speed with flapping frequency”, non-dimensionalised, for a sine wave (Fig. 5-4, "
      "from Vandenberghe et al.); so the cost of transport's numerator grows linearly with frequency (§5.2).";
  r.criterion = format(
      "reproduced if, above onset, a line fits Re against Re_f with R² ≥ %.2f and a positive slope; partly if R² ≥ "
      "%.2f with a positive slope.",
      kR2, kPartlyR2);
  r.size_note = format("%zu frequencies, 0.33 .. 2 Hz, amplitude %.3f m, noise-free.", freqs.size(), amplitude_m);
  r.ours = format(
      "%zu of %zu frequencies above onset; fit Re = %.0f + %.3f Re_f, R² = %.4f (the plant: U(1 Hz) = "
      "%.3f m/s).",
      ref.size(), freqs.size(), fit.intercept, fit.slope, fit.r2,
      speed[static_cast<std::size_t>(std::find(freqs.begin(), freqs.end(), 1.0) - freqs.begin())]);
  r.verdict = fit.slope > 0.0 && fit.r2 >= kR2         ? Verdict::Reproduced
              : fit.slope > 0.0 && fit.r2 >= kPartlyR2 ? Verdict::Partly
                                                       : Verdict::NotReproduced;
  r.key_ours = format("R² = %.3f, slope %.2f", fit.r2, fit.slope);
  r.key_thesis = "linear";
  r.numbers = {{"r2", fit.r2}, {"slope", fit.slope}, {"points_above_onset", double(ref.size())}};
  return r;
}

}  // namespace heave::reproduce::detail
