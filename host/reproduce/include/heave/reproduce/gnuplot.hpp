// The figures' files: a CSV table and a gnuplot script run into a PNG (Debian's gnuplot-nox,
// pngcairo, as `heave plot`). The script stays next to the PNG: `cd DIR && gnuplot <id>.gp`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace heave::reproduce {

// Writes a CSV with a header row; every row must have header.size() values.
void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& rows);

// Writes DIR/<id>.gp (terminal, output <id>.png, CSV settings, then `body`) and runs gnuplot in
// DIR. Returns the PNG's path. Throws ReproduceError when gnuplot is missing or fails.
std::filesystem::path plot_png(const std::filesystem::path& dir, const std::string& id, const std::string& body);

}  // namespace heave::reproduce
