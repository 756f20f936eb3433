// heave plot: PNGs of one or more learning runs (gnuplot, see heave/host/session/plot.hpp).
#include <cstdio>
#include <memory>

#include "heave/session/plot.hpp"

#include "commands.hpp"

namespace heave::cli {

void add_plot_command(CLI::App& app, int& exit_code) {
  struct Options {
    std::vector<std::string> runs;
    std::string out;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("plot", "Plot learning runs: reward vs flap (mean +/- 1 std for several runs) and waveforms");
  cmd->add_option("runs", o->runs, "run directories (written by heave learn / heave demo)")->required();
  cmd->add_option("--out", o->out,
                  "directory for the PNGs (default: the first run directory; with several runs, ./plots)");
  cmd->callback([o, &exit_code] {
    std::vector<std::filesystem::path> dirs(o->runs.begin(), o->runs.end());
    const std::filesystem::path out = !o->out.empty()    ? std::filesystem::path(o->out)
                                      : dirs.size() == 1 ? dirs[0]
                                                         : std::filesystem::path("plots");
    try {
      for (const auto& p : heave::session::plot_runs(dirs, out)) std::printf("%s\n", p.c_str());
    } catch (const heave::session::PlotError& e) {
      throw UsageError(e.what());
    }
    exit_code = 0;
  });
}

}  // namespace heave::cli
