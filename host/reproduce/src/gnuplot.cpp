// CSV tables and gnuplot PNGs (gnuplot.hpp).
#include "heave/reproduce/gnuplot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "heave/reproduce/figure.hpp"

namespace heave::reproduce {

namespace fs = std::filesystem;

namespace {
constexpr const char* kTerminal = "set terminal pngcairo size 900,600 enhanced font 'sans,11'\n";

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

void write_csv(const fs::path& path, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& rows) {
  std::ofstream out(path);
  if (!out) throw ReproduceError("cannot write " + path.string());
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
  out << '\n';
  char buf[40];
  for (const auto& row : rows) {
    if (row.size() != header.size())
      throw ReproduceError(path.string() + ": a row of " + std::to_string(row.size()) + " values, expected " +
                           std::to_string(header.size()));
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.9g", row[i]);
      out << (i ? "," : "") << buf;
    }
    out << '\n';
  }
  if (!out) throw ReproduceError("cannot write " + path.string());
}

fs::path plot_png(const fs::path& dir, const std::string& id, const std::string& body) {
  const fs::path script = dir / (id + ".gp"), png = dir / (id + ".png"), log = dir / (id + ".gnuplot.log");
  {
    std::ofstream gp(script);
    if (!gp) throw ReproduceError("cannot write " + script.string());
    gp << "# heave reproduce: `gnuplot " << id << ".gp` in this directory re-makes " << id << ".png\n"
       << kTerminal << "set output '" << id << ".png'\nset datafile separator comma\nset grid\n"
       << body << '\n';
  }
  fs::remove(png);
  const std::string cmd = "cd " + shell_quote(dir.string()) + " && gnuplot " + shell_quote(id + ".gp") + " > " +
                          shell_quote(log.filename().string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());  // NOLINT(concurrency-mt-unsafe): one shell per figure
  if (rc != 0 || !fs::exists(png) || fs::file_size(png) == 0) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str().find("not found") != std::string::npos)
      throw ReproduceError("gnuplot not found (install Debian's gnuplot-nox: scripts/setup.sh)");
    throw ReproduceError("gnuplot failed on " + script.string() + ": " + ss.str());
  }
  fs::remove(log);
  return png;
}

}  // namespace heave::reproduce
