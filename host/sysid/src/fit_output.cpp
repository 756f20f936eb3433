// The fitted plant file, the report and the plot (fit_output.hpp).
#include "heave/sysid/fit_output.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "heave/common/rig_spec.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/sysid/reward_prediction.hpp"

namespace heave::sysid {
namespace {

namespace fs = std::filesystem;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string trim(std::string_view s) {
  const auto a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string_view::npos ? std::string() : std::string(s.substr(a, b - a + 1));
}

std::string quote(const fs::path& p) {
  std::string q = "'";
  for (char c : p.string()) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::vector<Param> FitResult::not_identifiable() const {
  std::vector<Param> v;
  for (const Estimate& e : estimates)
    if (!e.identifiable) v.push_back(e.param);
  return v;
}

std::string fitted_plant_text(std::string_view start_text, const FitResult& r) {
  std::map<std::string, std::pair<double, std::string>> values;  // "table.key" -> value, note
  for (const Estimate& e : r.estimates)
    if (e.identifiable)
      values[std::string(info(e.param).table) + "." + std::string(info(e.param).key)] = {
          e.value, "# heave sysid: " + fmt("%.6g", e.value) + " +- " + fmt("%.2g", e.se) + " (start " +
                       fmt("%.6g", e.start) + ")"};
  if (r.noise_identifiable)
    values["sensors.load_cell_noise_N"] = {r.noise_N, "# heave sysid: " + fmt("%.6g", r.noise_N) + " +- " +
                                                          fmt("%.2g", r.noise_se_N) + " N, from the plate at rest"};
  if (r.gust_filter) {  // the filter took these as given: say so beside them
    const std::string note = "# heave sysid: the fit's gust filter took this from START (--gust-filter), not fitted";
    values["turbulence.relative_rms"] = {r.fitted.turbulence_rel, note};
    values["turbulence.correlation_time_s"] = {r.fitted.turbulence_corr_s, note};
  }
  std::ostringstream out;
  std::istringstream in{std::string(start_text)};
  std::string line, table;
  int replaced = 0;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (!t.empty() && t.front() == '[') table = trim(t.substr(1, t.find(']') - 1));
    const auto eq = t.find('=');
    if (!t.empty() && t.front() != '#' && t.front() != '[' && eq != std::string::npos) {
      const std::string key = trim(t.substr(0, eq));
      if (const auto it = values.find(table + "." + key); it != values.end()) {
        out << it->second.second << "\n" << key << " = " << fmt("%.9g", it->second.first) << "\n";
        ++replaced;
        continue;
      }
    }
    out << line << "\n";
  }
  if (replaced != static_cast<int>(values.size()))
    throw OutputError("the start plant file lacks " + std::to_string(values.size() - replaced) +
                      " of the fitted keys (expected a complete plant file: sim/plants/rigid.toml)");
  const std::string text = out.str();
  try {
    (void)sim::parse_plant_file(text, "the fitted plant");
  } catch (const heave::Error& e) {
    throw OutputError(std::string("the fitted plant file does not read back: ") + e.what());
  }
  return text;
}

std::string fit_report(const FitResult& r) {
  std::ostringstream o;
  char b[256];
  for (const Estimate& e : r.estimates) {
    const ParamInfo& pi = info(e.param);
    const std::string name = std::string(pi.table) + "." + std::string(pi.key);
    if (e.identifiable && r.bootstrap_replicas > 0)
      std::snprintf(b, sizeof b, "  %-36s %12.6g +- %-10.3g (start %g, %+.1f %%; output-error SE %.3g, bias %+.3g)\n",
                    name.c_str(), e.value, e.se, e.start, 100.0 * (e.value / e.start - 1.0), e.output_error_se,
                    e.bootstrap_bias);
    else if (e.identifiable)
      std::snprintf(b, sizeof b, "  %-36s %12.6g +- %-10.3g (start %g, %+.1f %%)\n", name.c_str(), e.value, e.se,
                    e.start, 100.0 * (e.value / e.start - 1.0));
    else
      std::snprintf(b, sizeof b, "  %-36s %12.6g   not identifiable, kept at START\n", name.c_str(), e.value);
    o << b;
  }
  if (r.noise_identifiable)
    std::snprintf(b, sizeof b, "  %-36s %12.6g +- %-10.3g (%d ticks at rest)\n", "sensors.load_cell_noise_N", r.noise_N,
                  r.noise_se_N, r.rest_ticks);
  else
    std::snprintf(b, sizeof b, "  %-36s %12.6g   not identifiable (%d ticks at rest, %d needed), kept at START\n",
                  "sensors.load_cell_noise_N", r.noise_N, r.rest_ticks, kMinRestTicks);
  o << b;
  std::snprintf(b, sizeof b,
                "misfit: force %.4g -> %.4g N rms, wing speed %.4g -> %.4g rad/s rms; %d residuals, "
                "autocorrelation %.1f (force) and %.1f (wing speed) samples; %d iterations, %.1f s\n",
                r.start_rms_force_N, r.rms_force_N, r.start_rms_rate_radps, r.rms_rate_radps, r.residuals,
                r.autocorrelation_force, r.autocorrelation_rate, r.iterations, r.seconds);
  o << b;
  std::snprintf(b, sizeof b,
                "first pass: cost %.6g from START, %.6g with the spin-down's parameters held first; kept the %s; noise "
                "scales: force %.3g N, wing speed %.3g rad/s (flapping), %.3g rad/s (coasting)\n",
                r.start_costs[0], r.start_costs[1], r.start_kept == 1 ? "second" : "first", r.force_scale_N,
                r.rate_scale_radps, r.coast_scale_radps);
  o << b;
  if (r.gust_filter) {
    std::snprintf(b, sizeof b,
                  "gust filter: the model flew with the turbulence a Kalman filter estimates from the force "
                  "(START's level and time, docs/sysid.md §1), so the misfit's end is of prediction errors; "
                  "polish: cost %.6g -> %.6g in %d model runs, %s\n",
                  r.polish_cost_before, r.polish_cost_after, r.polish_evaluations, r.polish_stop.c_str());
    o << b;
  }
  if (r.bootstrap_replicas > 0)
    o << "standard errors: a parametric bootstrap's, " << r.bootstrap_replicas
      << " replicas of the runs on the fitted plant refitted from START (the rms of replica - fitted: turbulence, "
         "noise and the fit's other minima; bias = their mean - fitted; docs/sysid.md §3)\n";
  else
    o << "standard errors: the " << (r.gust_filter ? "prediction" : "output")
      << "-error fit's (the sensors' noise, the misfit's autocorrelation); the plant's "
         "turbulence and another minimum of the fit are not in them (docs/sysid.md §3, §6; heave sysid "
         "--bootstrap N puts them in)\n";
  for (const Correlation& c : r.correlated) {
    std::snprintf(b, sizeof b,
                  "warning: %s and %s are correlated (r = %+.3f): the data tell mostly their combination\n",
                  std::string(info(c.a).key).c_str(), std::string(info(c.b).key).c_str(), c.r);
    o << b;
  }
  const auto missing = r.not_identifiable();
  for (const Estimate& e : r.estimates)
    if (!e.identifiable) o << "warning: " << info(e.param).key << " is not identifiable: " << e.reason << "\n";
  if (!missing.empty() || !r.noise_identifiable)
    o << "warning: the log does not identify every parameter; record one that does with `heave excite` "
         "(varied waveforms and a spin-down at rest, docs/sysid.md §4)\n";
  return o.str();
}

std::string reward_report(const FitResult& r) {
  std::ostringstream o;
  o << "rewards of the fitted model, noise-free, +- standard error (docs/sysid.md §3):\n";
  char b[256];
  for (Preset preset : {Preset::Sine, Preset::Square, Preset::Triangle}) {
    const Waveform w = Waveform::from_preset(preset, rig_spec::kNominalPeriod_s, rig_spec::kNominalAmplitude_m);
    const RewardPrediction p = predict_reward(r, w);
    std::snprintf(b, sizeof b, "  %-8s %8.4f +- %-8.3g%s\n", std::string(preset_name(preset)).c_str(), p.reward, p.se,
                  p.smooth ? "" : "  (not smooth within 2 % of the estimates: the standard error means little)");
    o << b;
  }
  if (r.bootstrap_replicas > 0)
    o << "  (from the bootstrap's covariance; the errors of parameters kept at START are not in these: docs/sysid.md "
         "§3)\n";
  else
    o << "  (the errors of parameters kept at START are not in these, nor the plant's turbulence: docs/sysid.md §5)\n";
  return o.str();
}

void plot_fit(const sim::PlantConfig& fitted, const LogData& data, const fs::path& png, double from_s, double seconds,
              bool gust_filter) {
  if (data.segments.empty()) throw OutputError("nothing to plot: no segment");
  const SegmentModel model(data.segments.front());
  const Prediction p = model.predict(fitted, gust_filter);
  const fs::path dir = png.parent_path().empty() ? fs::path(".") : png.parent_path();
  const std::string stem = png.stem().string();
  fs::create_directories(dir);
  {
    std::ofstream dat(dir / (stem + ".dat"));
    dat << "# t_s measured_force_N predicted_force_N measured_rate_radps predicted_rate_radps\n";
    const double t0 = std::min(from_s, std::max(0.0, model.duration_s() - seconds));
    for (std::size_t i = 0; i < p.t_s.size(); ++i) {
      if (p.t_s[i] < t0 || p.t_s[i] > t0 + seconds || std::isnan(p.rate_radps[i])) continue;
      dat << p.t_s[i] << ' ' << p.measured_force_N[i] << ' ' << p.force_N[i] << ' ' << p.measured_rate_radps[i] << ' '
          << p.rate_radps[i] << '\n';
    }
  }
  {
    std::ofstream gp(dir / (stem + ".gp"));
    gp << "# heave sysid: `gnuplot " << stem << ".gp` in this directory re-makes " << stem << ".png\n"
       << "set terminal pngcairo size 1000,700\nset output '" << stem << ".png'\nset multiplot layout 2,1\n"
       << "set grid\nset key top right\nset ylabel 'load-cell force [N]'\n"
       << "plot '" << stem << ".dat' u 1:2 w l lc rgb '#999999' t 'measured', '" << stem
       << ".dat' u 1:3 w l lw 2 lc rgb '#c03020' t 'fitted model'\n"
       << "set xlabel 'time in the segment [s]'\nset ylabel 'wing speed [rad/s]'\n"
       << "plot '" << stem << ".dat' u 1:4 w l lc rgb '#999999' t 'measured', '" << stem
       << ".dat' u 1:5 w l lw 2 lc rgb '#2040c0' t 'fitted model'\nunset multiplot\n";
  }
  const std::string cmd =
      "cd " + quote(dir) + " && gnuplot " + quote(stem + ".gp") + " > " + quote(stem + ".log") + " 2>&1";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(png))
    throw OutputError("gnuplot failed on " + (dir / (stem + ".gp")).string() + " (see " +
                      (dir / (stem + ".log")).string() + "; Debian's gnuplot-nox: scripts/setup.sh)");
}

}  // namespace heave::sysid
