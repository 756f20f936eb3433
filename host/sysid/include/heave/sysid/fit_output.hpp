// What `heave sysid` writes (docs/sysid.md §3): the fitted plant file, the report and the plot.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "heave/common/error.hpp"
#include "heave/sysid/fit.hpp"

namespace heave::sysid {

class OutputError : public heave::Error {
 public:
  using heave::Error::Error;
};

// START's plant-file text with every identifiable estimate and the noise level put in place of its
// key's value (the comments kept, one line above each changed key saying what the fit found). The
// result is parsed back with sim::parse_plant_file before it is returned (OutputError if it fails).
std::string fitted_plant_text(std::string_view start_text, const FitResult& result);

// The estimates with standard errors, the parameters not identified (and why), the correlation
// warnings and the misfit, as `heave sysid` prints them.
std::string fit_report(const FitResult& result);

// The fitted model's noise-free reward of the three presets at the nominal period and amplitude,
// each with its standard error (predict_reward), as `heave sysid` prints them.
std::string reward_report(const FitResult& result);

// measured vs predicted load-cell force and wing speed over `seconds` of the first segment, from
// its `from_s`: a PNG by gnuplot, with its .dat and .gp beside it (`gnuplot NAME.gp` in that
// directory re-makes it). gust_filter: the model as a fit with FitOptions::gust_filter flew it.
// OutputError when gnuplot is missing or fails.
void plot_fit(const sim::PlantConfig& fitted, const LogData& data, const std::filesystem::path& png,
              double from_s = 10.0, double seconds = 4.0, bool gust_filter = false);

}  // namespace heave::sysid
