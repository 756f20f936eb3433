// heave plot: PNGs of one or more learning runs (gnuplot, see heave/session/plot.hpp).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "heave/session/plot.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

// --reference LABEL=REWARD, e.g. "optimum=2.31" or "triangle, noise-free=2.05".
heave::session::PlotReference parse_reference(const std::string& text) {
  const auto eq = text.rfind('=');
  const std::string label = eq == std::string::npos ? "" : text.substr(0, eq);
  const std::string value = eq == std::string::npos ? "" : text.substr(eq + 1);
  char* end = nullptr;
  errno = 0;
  const double reward = std::strtod(value.c_str(), &end);
  if (label.empty() || value.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(reward))
    throw UsageError("--reference: '" + text + "' (expected LABEL=REWARD, e.g. optimum=2.31)");
  return {label, reward};
}

}  // namespace

void add_plot_command(CLI::App& app, int& exit_code) {
  struct Options {
    std::vector<std::string> runs;
    std::string out;
    std::vector<std::string> references;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "Plot learning runs: reward vs flap (mean +/- 1 std for runs of one setup) and waveforms");
  cmd->add_option("runs", o->runs, "run directories (written by heave learn / heave demo)")->required();
  cmd->add_option("--out", o->out,
                  "directory for the PNGs (default: the first run directory; with several runs, ./plots)");
  cmd->add_option("--reference", o->references,
                  "LABEL=REWARD: a horizontal line on the learning curve (an optimum, a preset's reward); repeatable");
  cmd->callback([o, &exit_code] {
    std::vector<std::filesystem::path> dirs(o->runs.begin(), o->runs.end());
    const std::filesystem::path out = !o->out.empty()    ? std::filesystem::path(o->out)
                                      : dirs.size() == 1 ? dirs[0]
                                                         : std::filesystem::path("plots");
    heave::session::PlotOptions options;
    for (const auto& r : o->references) options.references.push_back(parse_reference(r));
    try {
      for (const auto& p : heave::session::plot_runs(dirs, out, options)) std::printf("%s\n", p.c_str());
    } catch (const heave::session::PlotError& e) {
      throw UsageError(e.what());
    }
    exit_code = heave::exit_code::kSuccess;
  });
}

}  // namespace heave::cli
