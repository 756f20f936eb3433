// The parametric bootstrap (bootstrap.hpp): a short excitation of the shipped plant, fitted, and
// replicated twice on the fitted plant. The replicas' statistics are those of where their refits
// land; the rest a run logged is measured from it; apply_bootstrap swaps the standard errors and
// keeps the output-error ones.
#include "heave/sysid/bootstrap.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "heave/sim/plant_file.hpp"
#include "heave/sysid/excite.hpp"

namespace heave::sysid {
namespace {

namespace fs = std::filesystem;
constexpr double kSpinDown_s = 10.0;
constexpr int kFlaps = 8;
constexpr int kReplicas = 2;

class BootstrapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("heave_sysid_bootstrap_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    ExciteOptions eo;
    eo.flaps = kFlaps;
    eo.spin_down_s = kSpinDown_s;
    eo.seed = 3;
    ASSERT_TRUE(excite_in_process(start_, dir_ / "run", eo).ok);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  sim::PlantConfig start_ = sim::shipped_plant(sim::Wing::Rigid);
};

TEST_F(BootstrapTest, TheRestAfterTheLastFlapIsMeasuredFromTheLog) {
  const double rest = logged_rest_s(load_runs({dir_ / "run"}), excite_config({}, sim::Wing::Rigid).policy.period_s);
  EXPECT_NEAR(rest, kSpinDown_s, 1.5) << "the excitation held the plate at rest for " << kSpinDown_s << " s";
}

TEST_F(BootstrapTest, ReplicasAreRefitsOfFreshNoiseAndTheirErrorsReplaceTheOutputErrorOnes) {
  FitResult r = fit(start_, load_runs({dir_ / "run"}));
  BootstrapOptions bo;
  bo.replicas = kReplicas;
  bo.scratch = dir_ / "replicas";
  const BootstrapResult b = bootstrap(r, start_, {dir_ / "run"}, {}, {}, bo);
  ASSERT_EQ(b.replicas, kReplicas);
  ASSERT_EQ(b.estimates.size(), static_cast<std::size_t>(kReplicas));
  EXPECT_TRUE(fs::is_empty(bo.scratch)) << "replicas' run directories are removed";
  int differ = 0;
  const auto n = static_cast<Eigen::Index>(r.estimates.size());
  ASSERT_EQ(b.covariance.rows(), n);
  for (std::size_t j = 0; j < r.estimates.size(); ++j) {
    if (!r.estimates[j].identifiable) continue;
    for (const auto& v : b.estimates) EXPECT_TRUE(std::isfinite(v[j]));
    if (b.estimates[0][j] != b.estimates[1][j]) ++differ;
    // A mean square is at least the square of the mean; sd from the same sums.
    EXPECT_GE(b.rms_error[j] * b.rms_error[j], b.bias[j] * b.bias[j] * (1.0 - 1e-12));
    const double d0 = b.estimates[0][j] - r.estimates[j].value, d1 = b.estimates[1][j] - r.estimates[j].value;
    EXPECT_NEAR(b.bias[j], 0.5 * (d0 + d1), 1e-12 * (std::abs(d0) + std::abs(d1)));
    EXPECT_NEAR(b.spread[j], std::abs(d0 - d1) / std::sqrt(2.0), 1e-9 * std::abs(d0 - d1) + 1e-300);
  }
  EXPECT_GT(differ, 0) << "each replica has its own turbulence and sensor noise";
  EXPECT_LT((b.covariance - b.covariance.transpose()).norm(), 1e-12 * b.covariance.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(b.covariance);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-12 * eig.eigenvalues().maxCoeff());

  const FitResult before = r;
  apply_bootstrap(b, r);
  EXPECT_EQ(r.bootstrap_replicas, kReplicas);
  for (std::size_t j = 0; j < r.estimates.size(); ++j) {
    if (!r.estimates[j].identifiable) continue;
    EXPECT_EQ(r.estimates[j].se, b.rms_error[j]);
    EXPECT_EQ(r.estimates[j].output_error_se, before.estimates[j].se);
    EXPECT_EQ(r.estimates[j].value, before.estimates[j].value) << "the estimates themselves stay";
  }
}

TEST_F(BootstrapTest, ARunWithoutItsConfigIsRefusedByName) {
  fs::remove(dir_ / "run" / "config.toml");
  const FitResult r;  // the config is read before any replica runs
  BootstrapOptions bo;
  bo.replicas = kReplicas;
  bo.scratch = dir_ / "replicas";
  try {
    bootstrap(r, start_, {dir_ / "run"}, {}, {}, bo);
    FAIL() << "no DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("config"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find((dir_ / "run").string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace heave::sysid
