// The runner (reproduce.hpp): ids checked before anything runs, the report's table and sections.
#include "heave/reproduce/reproduce.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "heave/reproduce/parallel.hpp"

namespace heave::reproduce {
namespace {

TEST(Reproduce, UnknownFigureIsRefusedNamingTheValidIds) {
  ReproduceOptions o;
  o.ids = {"4-1a", "9-9"};
  o.out_dir = std::filesystem::path(::testing::TempDir()) / "reproduce-unknown";
  std::filesystem::remove_all(o.out_dir);
  try {
    run_figures(o);
    FAIL() << "an unknown id must throw";
  } catch (const ReproduceError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("9-9"), std::string::npos) << what;
    EXPECT_NE(what.find("4-1a, 4-1b"), std::string::npos) << what;
  }
  EXPECT_FALSE(std::filesystem::exists(o.out_dir)) << "refused before anything ran";
  o.ids = {"5-4"};
  o.jobs = 0;
  EXPECT_THROW(run_figures(o), ReproduceError);
}

TEST(Reproduce, ReportHasTheTableAndASectionPerFigure) {
  ReproduceOptions o;
  o.ids = {"5-4", "3-3"};
  o.jobs = 2;
  o.out_dir = std::filesystem::path(::testing::TempDir()) / "reproduce-report";
  std::filesystem::remove_all(o.out_dir);
  int started = 0, ended = 0;
  o.progress = [&](const std::string&, bool done, const FigureResult* r) {
    (done ? ended : started) += 1;
    if (done) {
      EXPECT_NE(r, nullptr);
    }
  };
  const auto results = run_figures(o);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].id, "5-4");
  EXPECT_EQ(results[1].id, "3-3");
  EXPECT_EQ(started, 2);
  EXPECT_EQ(ended, 2);
  std::ifstream in(o.out_dir / "report.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string md = ss.str();
  EXPECT_NE(md.find("| figure | verdict | ours | thesis | time |"), std::string::npos);
  for (const auto& r : results) {
    EXPECT_NE(md.find("## Fig. " + r.id), std::string::npos) << r.id;
    EXPECT_NE(md.find("| " + r.id + " | **" + std::string(verdict_name(r.verdict)) + "**"), std::string::npos);
    EXPECT_GT(r.seconds, 0.0);
  }
}

TEST(Parallel, RunsEveryIndexOnceAndRethrows) {
  std::vector<int> hits(50, 0);
  parallel_for(hits.size(), 3, [&](std::size_t i) { hits[i] += 1; });
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_THROW(parallel_for(10, 2,
                            [](std::size_t i) {
                              if (i == 7) throw std::runtime_error("seven");
                            }),
               std::runtime_error);
}

}  // namespace
}  // namespace heave::reproduce
