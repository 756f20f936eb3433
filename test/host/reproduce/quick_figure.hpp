// Runs one figure at the quick size into a fresh directory under the test's temp dir, and checks
// what every figure must give: its files, finite numbers, the report's pieces.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "heave/reproduce/figure.hpp"

namespace heave::reproduce::test {

inline FigureResult run_quick(const std::string& id) {
  const FigureSpec* spec = find_figure(id);
  EXPECT_NE(spec, nullptr) << id;
  if (!spec) return {};
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("reproduce-" + id);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  FigureResult r = spec->run({Size::Quick, dir, 2});
  for (const char* ext : {".csv", ".png", ".gp"}) {
    const auto f = dir / (id + ext);
    EXPECT_TRUE(std::filesystem::exists(f) && std::filesystem::file_size(f) > 0) << f;
  }
  for (const auto& [name, value] : r.numbers) EXPECT_TRUE(std::isfinite(value)) << id << " " << name;
  EXPECT_FALSE(r.thesis.empty());
  EXPECT_FALSE(r.criterion.empty());
  EXPECT_FALSE(r.ours.empty());
  EXPECT_FALSE(r.key_ours.empty());
  return r;
}

inline double num(const FigureResult& r, const std::string& name) {
  const auto it = r.numbers.find(name);
  EXPECT_NE(it, r.numbers.end()) << name;
  return it == r.numbers.end() ? NAN : it->second;
}

}  // namespace heave::reproduce::test
