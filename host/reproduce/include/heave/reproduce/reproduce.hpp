// Runs a set of figures (figure.hpp) and writes DIR/report.md: one section per figure (the thesis'
// statement, our numbers, the verdict) and a summary table (docs/reproduce.md).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "heave/reproduce/figure.hpp"

namespace heave::reproduce {

struct ReproduceOptions {
  std::vector<std::string> ids;  // empty: every figure
  Size size = Size::Quick;
  int jobs = 1;  // figures run on this many threads; a figure alone gets them for its runs
  std::filesystem::path out_dir;
  // Called (from the runner's threads, serialised) as each figure starts and ends.
  std::function<void(const std::string& id, bool done, const FigureResult* result)> progress;
};

// Throws ReproduceError naming an unknown id (with the valid ones) or jobs < 1, before any run.
std::vector<FigureResult> run_figures(const ReproduceOptions& options);

// The report's markdown: summary table then one section per result.
std::string report_markdown(const std::vector<FigureResult>& results, Size size, int jobs, double total_s);

}  // namespace heave::reproduce
