// Running figures and writing report.md (reproduce.hpp).
#include "heave/reproduce/reproduce.hpp"

#include <chrono>
#include <fstream>
#include <mutex>
#include <sstream>

#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"

namespace heave::reproduce {

namespace fs = std::filesystem;

std::vector<FigureResult> run_figures(const ReproduceOptions& options) {
  if (options.jobs < 1) throw ReproduceError("--jobs " + std::to_string(options.jobs) + ": expected at least 1");
  std::vector<const FigureSpec*> chosen;
  if (options.ids.empty())
    for (const auto& f : figures()) chosen.push_back(&f);
  for (const auto& id : options.ids) {
    const FigureSpec* f = find_figure(id);
    if (!f) throw ReproduceError("unknown figure '" + id + "' (expected one of " + figure_ids() + ")");
    chosen.push_back(f);
  }
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) throw ReproduceError("cannot create " + options.out_dir.string() + ": " + ec.message());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<FigureResult> results(chosen.size());
  std::mutex progress_mutex;
  // Figures in parallel when there are several; the one figure gets every job for its own runs.
  const int outer = chosen.size() > 1 ? options.jobs : 1;
  const int inner = chosen.size() > 1 ? 1 : options.jobs;
  parallel_for(chosen.size(), outer, [&](std::size_t i) {
    if (options.progress) {
      const std::lock_guard lock(progress_mutex);
      options.progress(chosen[i]->id, false, nullptr);
    }
    const auto start = std::chrono::steady_clock::now();
    FigureResult r = chosen[i]->run({options.size, options.out_dir, inner});
    r.id = chosen[i]->id;
    r.title = chosen[i]->title;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    results[i] = std::move(r);
    if (options.progress) {
      const std::lock_guard lock(progress_mutex);
      options.progress(chosen[i]->id, true, &results[i]);
    }
  });
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fs::path report = options.out_dir / "report.md";
  std::ofstream out(report);
  out << report_markdown(results, options.size, options.jobs, total_s);
  if (!out) throw ReproduceError("cannot write " + report.string());
  return results;
}

std::string report_markdown(const std::vector<FigureResult>& results, Size size, int jobs, double total_s) {
  std::ostringstream md;
  md << "# heave reproduce: the thesis' figures\n\n"
     << "Run: `heave reproduce" << (size == Size::Quick ? " --quick" : "") << " --jobs " << jobs << "`, "
     << (size == Size::Quick ? "quick (reduced counts, for CI)" : "full (the thesis' counts)") << ", "
     << detail::format("%.0f", total_s) << " s wall on " << jobs
     << " thread(s). Each verdict comes from a criterion fixed in the figure's source before the run "
        "(host/reproduce/src/fig_*.cpp); docs/reproduce.md says how to run it.\n\n"
     << "| figure | verdict | ours | thesis | time |\n|---|---|---|---|---|\n";
  for (const auto& r : results)
    md << "| " << r.id << " | **" << verdict_name(r.verdict) << "** | " << r.key_ours << " | " << r.key_thesis << " | "
       << detail::format("%.1f s", r.seconds) << " |\n";
  for (const auto& r : results) {
    md << "\n## Fig. " << r.id << ": " << r.title << "\n\n![" << r.id << "](" << r.id << ".png)\n\n"
       << "**Thesis.** " << r.thesis << "\n\n**Criterion.** " << r.criterion << "\n\n**Size.** " << r.size_note
       << "\n\n**Ours.** " << r.ours << "\n\n**Verdict: " << verdict_name(r.verdict) << ".** Data: `" << r.id
       << ".csv`, plot script `" << r.id << ".gp`.\n";
  }
  return md.str();
}

}  // namespace heave::reproduce
