// `heave reproduce`: the thesis' figures regenerated (heave/reproduce, docs/reproduce.md). Parses
// the flags, prints progress and the summary; the work is in the library.
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "heave/reproduce/reproduce.hpp"
#include "heave/session/progress.hpp"

#include "commands.hpp"

namespace heave::cli {

namespace {

struct ReproduceFlags {
  std::string figures;  // "4-1a,4-3"; "" = all
  bool quick = false;
  int jobs = 1;
  std::string out;
};

std::vector<std::string> split_ids(const std::string& text) {
  std::vector<std::string> ids;
  std::stringstream ss(text);
  for (std::string id; std::getline(ss, id, ',');)
    if (!id.empty()) ids.push_back(id);
  return ids;
}

void run_reproduce(const ReproduceFlags& f, int& exit_code) {
  reproduce::ReproduceOptions o;
  o.ids = split_ids(f.figures);
  for (const auto& id : o.ids)
    if (!reproduce::find_figure(id))
      throw UsageError("--figure: unknown figure '" + id + "' (expected one of " + reproduce::figure_ids() + ")");
  if (f.jobs < 1) throw UsageError("--jobs: " + std::to_string(f.jobs) + " (expected at least 1)");
  o.size = f.quick ? reproduce::Size::Quick : reproduce::Size::Full;
  o.jobs = f.jobs;
  o.out_dir = f.out;
  const bool tty = session::is_terminal(stderr);
  const std::size_t total = o.ids.empty() ? reproduce::figures().size() : o.ids.size();
  std::size_t finished = 0;
  const auto t0 = std::chrono::steady_clock::now();
  o.progress = [&](const std::string& id, bool done, const reproduce::FigureResult* r) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!done) {
      if (tty) std::fprintf(stderr, "[%5.0f s] %zu/%zu done, Fig. %s started\n", t, finished, total, id.c_str());
      return;
    }
    ++finished;
    std::fprintf(stderr, "[%5.0f s] %zu/%zu Fig. %-4s %-15s %6.1f s  %s\n", t, finished, total, id.c_str(),
                 std::string(reproduce::verdict_name(r->verdict)).c_str(), r->seconds, r->key_ours.c_str());
  };
  std::printf("heave reproduce: %zu figure(s), %s, %d job(s) -> %s\n", total, f.quick ? "quick" : "full", f.jobs,
              f.out.c_str());
  const auto results = reproduce::run_figures(o);
  std::printf("\n%-5s %-15s %8s  ours | thesis\n", "fig", "verdict", "time");
  for (const auto& r : results)
    std::printf("%-5s %-15s %7.1fs  %s | %s\n", r.id.c_str(), std::string(reproduce::verdict_name(r.verdict)).c_str(),
                r.seconds, r.key_ours.c_str(), r.key_thesis.c_str());
  std::printf("\nreport: %s/report.md\n", f.out.c_str());
  exit_code = 0;
}

}  // namespace

void add_reproduce_command(CLI::App& app, int& exit_code) {
  auto f = std::make_shared<ReproduceFlags>();
  CLI::App* cmd =
      app.add_subcommand("reproduce", "The thesis' figures regenerated: PNG, CSV and a report with verdicts");
  cmd->add_option("--figure", f->figures, "figure ids, comma-separated (default: all): " + reproduce::figure_ids());
  cmd->add_flag("--quick", f->quick, "reduced counts (CI); default: the thesis' full counts");
  cmd->add_option("--jobs", f->jobs, "threads: figures, or one figure's independent runs")->capture_default_str();
  cmd->add_option("--out", f->out, "output directory (PNGs, CSVs, report.md)")->required();
  cmd->callback([f, &exit_code] { run_reproduce(*f, exit_code); });
}

}  // namespace heave::cli
