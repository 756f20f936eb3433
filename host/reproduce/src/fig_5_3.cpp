// Fig. 5-3 (thesis §5.1.2): two policies that differ like consecutive learning trials (the sine and
// the sine with knots ±0.05) alternated, kHold flaps each, reward per flap at each position of the
// cycle averaged over many cycles, on the rigid wing through the firmware core on the simulated rig
// (simrig::run_closed_loop with a fixed schedule: plant + emulated CAN devices + RigCore tracking
// the spline, the policies double-buffered and swapped at period boundaries, each reward the
// firmware's own trial). The noise-free cycle gives the transient's shape.
#include <array>
#include <cstdint>

#include "heave/common/rig_spec.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/simrig/closed_loop.hpp"
#include "heave/simrig/sim_rig.hpp"
#include "heave/trial_t.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

constexpr int kHold = 6;  // flaps per policy
constexpr int kSettleFlaps = 60;
constexpr double kKick_radps = 0.5;  // spin given as the run starts (the symmetric rigid wing needs one)
constexpr int kFullCycles = 150, kQuickCycles = 30;  // thesis: 150
constexpr std::array<double, 5> kStep = {0.05, -0.05, 0.05, 0.05, -0.05};

// Criterion (fixed before the run). Thesis: "it takes two flaps to converge to the correct cost for
// a policy after a change, but the direction of change is correct, even if the magnitude is not."
// On the noise-free cycle, for both changes: the first flap after the change moves the way the
// settled rewards differ (direction), and the second flap is within kConvergedFraction of the step
// between the settled rewards (converged in two flaps). Reproduced: both, for both changes. Partly:
// direction right for both changes. Else not reproduced.
constexpr double kConvergedFraction = 0.25;

struct Cycle {
  std::vector<double> mean, sd;
};

// The schedule: kSettleFlaps of a, then cycles of (b for kHold, a for kHold), one trial a period as
// the host sends them; the rig's reward for each.
Cycle protocol(const sim::PlantConfig& c, const Waveform& a, const Waveform& b, int cycles) {
  const simrig::PolicySchedule schedule = [&](int period) -> const Waveform& {
    return period >= kSettleFlaps && (period - kSettleFlaps) % (2 * kHold) < kHold ? b : a;
  };
  const auto records = simrig::run_closed_loop(c, simrig::simulated_rig_config(), schedule, cycles * 2 * kHold,
                                               kSettleFlaps, kKick_radps);
  constexpr auto kLate = static_cast<std::uint32_t>(heave::trial_t::POLICY_LATE);
  std::vector<double> sum(2 * kHold, 0.0), sq(2 * kHold, 0.0);
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].flags & kLate)  // the schedule would have slipped by a period
      throw ReproduceError(format("fig 5-3: the rig ran flap %d late (flags %u)", records[i].flap, records[i].flags));
    const double r = records[i].reward;
    sum[i % (2 * kHold)] += r / cycles;
    sq[i % (2 * kHold)] += r * r / cycles;
  }
  Cycle out{sum, {}};
  for (std::size_t k = 0; k < sum.size(); ++k) out.sd.push_back(std::sqrt(std::max(0.0, sq[k] - sum[k] * sum[k])));
  return out;
}

}  // namespace

FigureResult fig_5_3(const FigureContext& ctx) {
  const int cycles = ctx.size == Size::Full ? kFullCycles : kQuickCycles;
  const Waveform::Params s =
      Waveform::from_preset(Preset::Sine, rig_spec::kNominalPeriod_s, rig_spec::kNominalAmplitude_m)
          .normalized_params();
  Waveform::Params p = s;
  for (std::size_t i = 0; i < 5; ++i) p[i] += kStep[i];
  const Waveform a(s, rig_spec::kNominalPeriod_s, rig_spec::kNominalAmplitude_m);
  const Waveform b(p, rig_spec::kNominalPeriod_s, rig_spec::kNominalAmplitude_m);
  sim::PlantConfig quiet = sim::PlantConfig::for_wing(sim::Wing::Rigid);
  quiet.noise_level = 0.0;
  sim::PlantConfig noisy = sim::PlantConfig::for_wing(sim::Wing::Rigid);
  noisy.seed = 5;
  const Cycle clean = protocol(quiet, a, b, 1), avg = protocol(noisy, a, b, cycles);
  const auto settled = [&](std::size_t first) {  // flaps 3.. of the hold starting at `first`
    double m = 0.0;
    for (std::size_t k = first + 2; k < first + kHold; ++k) m += clean.mean[k] / double(kHold - 2);
    return m;
  };
  const double settled_b = settled(0), settled_a = settled(kHold), step = settled_a - settled_b;
  // Change to a at position kHold (from b at kHold - 1); change to b at position 0 (from a at the end).
  const bool dir_a = (clean.mean[kHold] - clean.mean[kHold - 1]) * step > 0.0;
  const bool dir_b = (clean.mean[0] - clean.mean[2 * kHold - 1]) * (-step) > 0.0;
  const double second_a = std::abs(clean.mean[kHold + 1] - settled_a) / std::abs(step);
  const double second_b = std::abs(clean.mean[1] - settled_b) / std::abs(step);
  const double first_a = (clean.mean[kHold] - settled_a) / std::abs(step);
  const bool converged = second_a <= kConvergedFraction && second_b <= kConvergedFraction;
  std::vector<std::vector<double>> rows;
  for (std::size_t k = 0; k < 2 * kHold; ++k)
    rows.push_back({double(k + 1), k < kHold ? 1.0 : 0.0, clean.mean[k], avg.mean[k], avg.sd[k] / std::sqrt(cycles)});
  FigureResult r;
  write_csv(ctx.out_dir / "5-3.csv", {"flap", "policy_b", "reward_noise_free", "reward_mean", "reward_se"}, rows);
  r.files.push_back(ctx.out_dir / "5-3.csv");
  r.files.push_back(plot_png(
      ctx.out_dir, "5-3",
      format("set xlabel 'flap in the cycle (policy B for 1-%d, A for %d-%d)'\nset ylabel 'reward'\nset xtics 1\n"
             "plot '5-3.csv' every ::1 using 1:4:5 with yerrorlines lw 2 title 'mean over %d cycles (noisy plant, ± "
             "SE)', '' every ::1 using 1:3 with linespoints lw 2 dt 2 title 'noise-free'",
             kHold, kHold + 1, 2 * kHold, cycles)));
  r.thesis =
      "Alternating two policies (differing like consecutive trials), reward per trial averaged over 150 cycles: “it "
      "takes two flaps to converge to the correct cost for a policy after a change, but the direction of change is "
      "correct, even if the magnitude is not” (Fig. 5-3).";
  r.criterion = format(
      "on the noise-free cycle, for both changes: the first flap moves the way the settled rewards differ, and the "
      "second flap is within %.0f %% of the step of its settled value. Reproduced: both; partly: direction only.",
      100.0 * kConvergedFraction);
  r.size_note = format(
      "%d flaps per policy, %d cycles on the noisy plant (seed 5) after centering and %d settling flaps of A, "
      "through the firmware core (rewards the rig's own trials); the noise-free cycle once.",
      kHold, cycles, kSettleFlaps);
  r.ours = format(
      "Settled rewards A %.4f, B %.4f (step %.4f). First flap of A after the change %+.0f %% of the step off its "
      "settled value; second flap %.0f %% (A), %.0f %% (B). Direction right: A %s, B %s.",
      settled_a, settled_b, step, 100.0 * first_a, 100.0 * second_a, 100.0 * second_b, dir_a ? "yes" : "no",
      dir_b ? "yes" : "no");
  r.verdict = dir_a && dir_b && converged ? Verdict::Reproduced
              : dir_a && dir_b            ? Verdict::Partly
                                          : Verdict::NotReproduced;
  r.key_ours =
      format("first flap %+.0f %% of step, right direction: %s", 100.0 * first_a, dir_a && dir_b ? "yes" : "no");
  r.key_thesis = "two flaps to converge, direction right";
  r.numbers = {{"step", step},
               {"first_flap_fraction", first_a},
               {"second_flap_fraction_a", second_a},
               {"second_flap_fraction_b", second_b},
               {"direction_right", dir_a && dir_b ? 1.0 : 0.0}};
  return r;
}

}  // namespace heave::reproduce::detail
