// heave waveform: print a policy's knots, peak velocity and acceleration, and the validation verdict.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "heave/common/waveform.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

struct WaveformOptions {
  std::string preset;
  std::string params;
  double period_s = 1.0;
  double amplitude_m = 0.03;
  WaveformLimits limits;
  bool json = false;
};

void print_text(const Waveform& w, const std::vector<Violation>& v) {
  std::printf("period_s     %.6g\namplitude_m  %.6g\nknots_m     ", w.period_s(), w.amplitude_m());
  for (double k : w.knots_m()) std::printf(" %.6g", k);
  std::printf("\npeak_speed_mps   %.6g\npeak_accel_mps2  %.6g\n", w.peak_speed_mps(), w.peak_accel_mps2());
  if (v.empty()) {
    std::printf("valid        yes\n");
  } else {
    std::printf("valid        no\n");
    for (const auto& x : v) std::printf("  %s: %s\n", x.limit.c_str(), x.message.c_str());
  }
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

void print_json(const Waveform& w, const std::vector<Violation>& v) {
  std::printf("{\"period_s\": %.17g, \"amplitude_m\": %.17g, \"knots_m\": [", w.period_s(), w.amplitude_m());
  const auto k = w.knots_m();
  for (std::size_t i = 0; i < k.size(); ++i) std::printf("%s%.17g", i ? ", " : "", k[i]);
  std::printf("], \"peak_speed_mps\": %.17g, \"peak_accel_mps2\": %.17g, \"valid\": %s, \"violations\": [",
              w.peak_speed_mps(), w.peak_accel_mps2(), v.empty() ? "true" : "false");
  for (std::size_t i = 0; i < v.size(); ++i)
    std::printf("%s{\"limit\": \"%s\", \"value\": %.17g, \"bound\": %.17g, \"message\": \"%s\"}", i ? ", " : "",
                v[i].limit.c_str(), v[i].value, v[i].bound, json_escape(v[i].message).c_str());
  std::printf("]}\n");
}

}  // namespace

void add_waveform_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<WaveformOptions>();
  CLI::App* cmd = app.add_subcommand("waveform", "Print a policy waveform's knots, peaks and validation verdict");
  auto* preset = cmd->add_option("--preset", opt->preset, "sine | square | triangle");
  auto* params = cmd->add_option("--params", opt->params, "five shape parameters a,b,c,d,e (knots 1..5)");
  preset->excludes(params);
  cmd->add_option("--period", opt->period_s, "period T [s]")->capture_default_str();
  cmd->add_option("--amplitude", opt->amplitude_m, "peak |z| [m]")->capture_default_str();
  cmd->add_option("--max-amplitude", opt->limits.max_amplitude_m, "rig travel limit [m]")->capture_default_str();
  cmd->add_option("--max-speed", opt->limits.max_speed_mps, "rig speed limit [m/s]")->capture_default_str();
  cmd->add_option("--max-accel", opt->limits.max_accel_mps2, "rig acceleration limit [m/s^2]")->capture_default_str();
  cmd->add_flag("--json", opt->json, "machine-readable output");
  cmd->callback([opt, &exit_code] {
    Waveform::Params p{};
    if (!opt->preset.empty()) {
      const auto pr = parse_preset(opt->preset);
      if (!pr) throw UsageError("--preset: unknown preset '" + opt->preset + "' (expected sine, square or triangle)");
      p = Waveform::preset_params(*pr);
    } else if (!opt->params.empty()) {
      const auto v = parse_list(opt->params, "--params");
      if (v.size() != Waveform::kNumParams)
        throw UsageError("--params: got " + std::to_string(v.size()) + " values, expected exactly 5 (knots 1..5)");
      std::copy(v.begin(), v.end(), p.begin());
    } else {
      throw UsageError("give --preset NAME or --params a,b,c,d,e");
    }
    const Waveform w(p, opt->period_s, opt->amplitude_m);
    const auto violations = w.validate(opt->limits);
    if (opt->json)
      print_json(w, violations);
    else
      print_text(w, violations);
    exit_code = violations.empty() ? 0 : 3;
  });
}

}  // namespace heave::cli
