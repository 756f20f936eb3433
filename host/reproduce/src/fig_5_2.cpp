// Fig. 5-2 (thesis §5.1.1): the learner's mean waveform at the start, the middle and the end of a
// learning run on the rigid wing (from a sine), and the final waveform of a run on the pitching
// wing (T = 2 s), against the triangle. Shapes are compared by heave::shape_distance (RMS over a
// period, in units of the amplitude).
#include <array>

#include "heave/common/rig_spec.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"
#include "learning_run.hpp"

namespace heave::reproduce::detail {

namespace {

constexpr int kFullFlaps = 1000, kQuickFlaps = 200;
constexpr int kSamples = 120;  // points per waveform in the CSV

// Criterion (fixed before the run). Thesis: the rigid wing "converged to a solution very similar to
// a triangle wave", and the pitching wing to "a different optimal waveform". Two checks: (1) the
// rigid run's final shape is closer to the triangle than kCloser × its start's distance; (2) the
// pitching run's final shape is further from the triangle than kDifferent × the rigid final's.
// Reproduced: both. Partly: one. Else not reproduced.
constexpr double kCloser = 0.5, kDifferent = 2.0;

Waveform shape(const std::array<double, 5>& p) { return Waveform(p, 1.0, rig_spec::kNominalAmplitude_m); }

}  // namespace

FigureResult fig_5_2(const FigureContext& ctx) {
  const int flaps = ctx.size == Size::Full ? kFullFlaps : kQuickFlaps;
  std::array<LearningRun, 2> runs;
  parallel_for(2, ctx.jobs, [&](std::size_t i) {
    const sim::Wing wing = i == 0 ? sim::Wing::Rigid : sim::Wing::Pitching;
    runs[i] =
        run_learning(wing, Preset::Sine, flaps, 1,
                     ctx.out_dir / "runs" / format("5-2-%s-sine-seed1", std::string(sim::wing_name(wing)).c_str()));
  });
  const auto& means = runs[0].curve.means;
  if (means.empty()) throw ReproduceError("Fig. 5-2: the rigid run recorded no trials");
  const Waveform initial = shape(runs[0].curve.start), middle = shape(means[means.size() / 2]);
  const Waveform rigid_final = shape(runs[0].final_params), pitching_final = shape(runs[1].final_params);
  const Waveform tri = Waveform::from_preset(Preset::Triangle, 1.0, rig_spec::kNominalAmplitude_m);
  const double d_start = shape_distance(initial, tri), d_rigid = shape_distance(rigid_final, tri);
  const double d_pitch = shape_distance(pitching_final, tri);
  const bool closer = d_rigid<kCloser * d_start, different = d_pitch> kDifferent * d_rigid;
  std::vector<std::vector<double>> rows;
  const double a = rig_spec::kNominalAmplitude_m;
  for (int k = 0; k <= kSamples; ++k) {
    const double t = double(k) / kSamples;
    rows.push_back({t, initial.z(t) / a, middle.z(t) / a, rigid_final.z(t) / a, pitching_final.z(t) / a, tri.z(t) / a});
  }
  FigureResult r;
  write_csv(ctx.out_dir / "5-2.csv",
            {"t_over_T", "rigid_initial", "rigid_middle", "rigid_final", "pitching_final", "triangle"}, rows);
  r.files.push_back(ctx.out_dir / "5-2.csv");
  r.files.push_back(
      plot_png(ctx.out_dir, "5-2",
               "set xlabel 't / T'\nset ylabel 'z / A'\nset key outside bottom center horizontal\n"
               "plot '5-2.csv' every ::1 using 1:2 with lines lw 2 title 'rigid, initial', '' every ::1 "
               "using 1:3 with lines lw 2 title 'rigid, intermediate', '' every ::1 using 1:4 with lines "
               "lw 3 title 'rigid, final', '' every ::1 using 1:5 with lines lw 2 title 'pitching, final', "
               "'' every ::1 using 1:6 with lines dt 2 lc rgb 'black' title 'triangle'"));
  r.thesis =
      "A series of waveforms (initial, intermediate, final) during learning on the rigid plate: it “converged to a "
      "solution very similar to a triangle wave”; on the wing free to pitch “we found a different optimal waveform” "
      "(Fig. 5-2, §5.1.1).";
  r.criterion = format(
      "reproduced if the rigid run's final shape is closer to the triangle than %.1f × its start's distance and the "
      "pitching run's final shape is further from the triangle than %.1f × the rigid final's; partly if one holds.",
      kCloser, kDifferent);
  r.size_note =
      format("one run of %d flaps from a sine on each wing (rigid T = 1 s, pitching T = 2 s), seed 1.", flaps);
  r.ours = format(
      "Distance to the triangle (RMS, units of A): rigid start %.3f, intermediate %.3f, final %.3f; "
      "pitching final %.3f. Final rewards (noise-free): rigid %.3f (start %.3f), pitching %.3f (start %.3f).",
      d_start, shape_distance(middle, tri), d_rigid, d_pitch, runs[0].final_reward, runs[0].start_reward,
      runs[1].final_reward, runs[1].start_reward);
  r.verdict = closer && different   ? Verdict::Reproduced
              : closer || different ? Verdict::Partly
                                    : Verdict::NotReproduced;
  r.key_ours = format("rigid to triangle %.3f → %.3f; pitching %.3f", d_start, d_rigid, d_pitch);
  r.key_thesis = "rigid ≈ triangle; pitching differs";
  r.numbers = {
      {"rigid_start_distance", d_start}, {"rigid_final_distance", d_rigid}, {"pitching_final_distance", d_pitch}};
  return r;
}

}  // namespace heave::reproduce::detail
