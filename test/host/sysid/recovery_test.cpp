// Recovery (docs/sysid.md §3): three seeded plants whose fitted parameters are perturbed 20-50 %
// away from sim/plants/rigid.toml (each by a factor the fit never sees) run `heave excite`'s
// excitation in-process at noise level 1; the fit starts from the shipped rigid plant, and its
// standard errors are a closed-loop bootstrap's (bootstrap.hpp: the turbulence and the fit's other
// minima in them, which the output-error ones leave out). Every
// identifiable estimate must lie within 10 % or within 2 standard errors of the truth, the noise
// level too, and the fitted model must predict the noise-free reward (steady_reward) of 5
// waveforms the fit never saw within 3 % of the true plant's.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "heave/sim/plant_file.hpp"
#include "heave/sim/prescribed_run.hpp"
#include "heave/sysid/bootstrap.hpp"
#include "heave/sysid/excite.hpp"
#include "heave/sysid/fit.hpp"
#include "heave/sysid/fit_output.hpp"
#include "heave/sysid/log_data.hpp"
#include "heave/sysid/reward_prediction.hpp"

#include "perturbed_plant.hpp"

namespace heave::sysid {
namespace {

namespace fs = std::filesystem;
constexpr double kEstimateTolerance = 0.10;  // relative, or
constexpr double kStandardErrors = 2.0;
constexpr double kRewardTolerance = 0.03;
constexpr int kExciteFlaps = 60;
constexpr int kReplicas = 8;  // the bootstrap's (docs/sysid.md §3)

// Five waveforms of the rig's range, none the excitation's sine start or one of its draws.
std::vector<Waveform> held_out_waveforms() {
  return {Waveform::from_preset(Preset::Triangle, 1.0, 0.05), Waveform::from_preset(Preset::Square, 1.0, 0.05),
          Waveform({0.3, 0.8, 1.0, 0.8, 0.3}, 1.0, 0.05), Waveform({0.1, 0.5, 1.0, 0.9, 0.4}, 1.0, 0.05),
          Waveform::from_preset(Preset::Triangle, 1.0, 0.035)};
}

// The plant's excitation run. HEAVE_SYSID_LOGS=DIR keeps each plant's run in DIR and reuses it
// (the excitation is seeded, so the log is the same): for measuring changes of the fit alone.
fs::path excitation_run(std::uint64_t seed, const sim::PlantConfig& truth, bool& kept) {
  const char* keep = std::getenv("HEAVE_SYSID_LOGS");
  kept = keep != nullptr;
  const fs::path dir = keep ? fs::path(keep) / ("plant_" + std::to_string(seed))
                            : fs::temp_directory_path() /
                                  ("heave_sysid_recovery_" + std::to_string(::getpid()) + "_" + std::to_string(seed));
  if (!keep || !fs::exists(dir / "events.lcmlog")) {
    fs::remove_all(dir);
    ExciteOptions eo;
    eo.flaps = kExciteFlaps;
    eo.seed = seed;
    const ExciteResult ex = excite_in_process(truth, dir, eo);
    EXPECT_TRUE(ex.ok) << ex.outcome;
  }
  return dir;
}

void check_recovery(std::uint64_t seed) {
  const sim::PlantConfig truth = perturbed_plant(seed);
  bool keep = false;
  const fs::path dir = excitation_run(seed, truth, keep);
  const LogData data = load_runs({dir});
  FitOptions fo;
  fo.progress = std::getenv("HEAVE_SYSID_PROGRESS") != nullptr;
  const sim::PlantConfig start = sim::shipped_plant(sim::Wing::Rigid);
  FitResult r = fit(start, data, fo);
  BootstrapOptions bo;
  bo.replicas = kReplicas;
  bo.scratch = dir.string() + "_replicas";
  apply_bootstrap(bootstrap(r, start, {dir}, {}, fo, bo), r);
  fs::remove_all(bo.scratch);
  if (!keep) fs::remove_all(dir);
  std::printf("seed %llu:\n%s", static_cast<unsigned long long>(seed), fit_report(r).c_str());
  int identified = 0;
  for (const Estimate& e : r.estimates) {
    const double t = get(truth, e.param);
    std::printf("  %-24s truth %.6g  estimate %.6g +- %.3g (%+.1f %%, %+.1f SE)\n",
                std::string(info(e.param).key).c_str(), t, e.value, e.se, 100.0 * (e.value / t - 1.0),
                (e.value - t) / e.se);
    if (!e.identifiable) {
      EXPECT_EQ(e.value, e.start) << info(e.param).key << " is kept at START when not identifiable";
      continue;
    }
    ++identified;
    const double err = std::abs(e.value - t);
    EXPECT_TRUE(err <= kEstimateTolerance * t || err <= kStandardErrors * e.se)
        << info(e.param).key << ": estimate " << e.value << " +- " << e.se << ", truth " << t;
  }
  EXPECT_GE(identified, 4) << "the excitation identifies at least the force model";
  ASSERT_TRUE(r.noise_identifiable) << "the spin-down holds the plate at rest";
  const double noise_err = std::abs(r.noise_N - truth.load_cell_noise_N);
  EXPECT_TRUE(noise_err <= kEstimateTolerance * truth.load_cell_noise_N || noise_err <= kStandardErrors * r.noise_se_N)
      << "noise " << r.noise_N << " +- " << r.noise_se_N << ", truth " << truth.load_cell_noise_N;
  for (const Waveform& w : held_out_waveforms()) {
    const double rt = sim::steady_reward(truth, w);
    const RewardPrediction p = predict_reward(r, w);
    std::printf("  reward: truth %.5g fitted %.5g +- %.3g (%+.2f %%, %+.1f SE); elasticities", rt, p.reward, p.se,
                100.0 * (p.reward / rt - 1.0), (p.reward - rt) / p.se);
    for (double el : p.elasticity) std::printf(" %+.2f", el);
    if (!p.smooth) std::printf("; not smooth within 2 %% steps");
    std::printf("\n");
    EXPECT_NEAR(p.reward, rt, kRewardTolerance * std::abs(rt));
  }
}

// From a START near the truth (the truth itself) with the gust filter, every identifiable estimate
// within 10 %: the turbulence's bias gone (docs/sysid.md §6: without the filter two plants' wake
// decay comes out 19-28 % short from the truth; with it, plant C's is still 14 % short).
void check_near_start(std::uint64_t seed) {
  const sim::PlantConfig truth = perturbed_plant(seed);
  bool keep = false;
  const fs::path dir = excitation_run(seed, truth, keep);
  const LogData data = load_runs({dir});
  if (!keep) fs::remove_all(dir);
  FitOptions fo;
  fo.gust_filter = true;
  const FitResult r = fit(truth, data, fo);
  std::printf("seed %llu, from the truth with the gust filter:\n%s", static_cast<unsigned long long>(seed),
              fit_report(r).c_str());
  EXPECT_TRUE(r.gust_filter);
  EXPECT_LE(r.polish_cost_after, r.polish_cost_before);
  for (const Estimate& e : r.estimates) {
    const double t = get(truth, e.param);
    std::printf("  %-24s truth %.6g  estimate %.6g (%+.1f %%)\n", std::string(info(e.param).key).c_str(), t, e.value,
                100.0 * (e.value / t - 1.0));
    if (e.identifiable) {
      EXPECT_NEAR(e.value, t, kEstimateTolerance * t) << info(e.param).key;
    }
  }
}

TEST(Recovery, PlantA) { check_recovery(11); }
TEST(Recovery, PlantB) { check_recovery(22); }
TEST(Recovery, PlantC) { check_recovery(33); }
TEST(RecoveryNearStart, PlantA) { check_near_start(11); }
TEST(RecoveryNearStart, PlantB) { check_near_start(22); }
TEST(RecoveryNearStart, PlantC) { check_near_start(33); }

}  // namespace
}  // namespace heave::sysid
