#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "commands.hpp"

namespace heave::cli {
namespace {

std::atomic<bool> g_stop_signalled{false};
extern "C" void on_stop_signal(int /*sig*/) { g_stop_signalled.store(true); }

constexpr std::size_t kMaxSuggestionDistance = 3;  // "--total-varience" -> "--total-variance" is 1

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d < best_d) best_d = d, best = n;
  }
  return best_d <= std::min(kMaxSuggestionDistance, std::max<std::size_t>(1, word.size() / 3)) ? best : "";
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// The option of `app` named `flag` ("--x" or "-x"), or null.
const CLI::Option* find_flag(const CLI::App& app, const std::string& flag) {
  for (const CLI::Option* o : app.get_options()) {
    const bool is_long = flag.rfind("--", 0) == 0;
    const std::string bare = flag.substr(is_long ? 2 : 1);
    const auto& names = is_long ? o->get_lnames() : o->get_snames();
    if (std::find(names.begin(), names.end(), bare) != names.end()) return o;
  }
  return nullptr;
}

std::vector<std::string> long_flags(const CLI::App& app) {
  std::vector<std::string> out;
  for (const CLI::Option* o : app.get_options())
    for (const auto& n : o->get_lnames()) out.push_back("--" + n);
  return out;
}

}  // namespace

CLI::Option* add_seed_option(CLI::App* cmd, std::uint64_t& seed, const std::string& what) {
  const CLI::Validator whole_number(
      [](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const bool digits =
            !text.empty() && std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
        (void)std::strtoull(text.c_str(), &end, 10);
        if (digits && errno != ERANGE && *end == '\0') return {};
        return "'" + text + "' is not a seed (expected a whole number from 0 to 18446744073709551615)";
      },
      "UINT64");
  return cmd->add_option("--seed", seed, what)->check(whole_number)->capture_default_str();
}

std::optional<std::string> explain_unknown_word(const CLI::App& app, int argc, const char* const* argv) {
  const CLI::App* cur = &app;
  std::string path = "heave";  // app.get_name() is argv[0] after a parse
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--") break;
    if (word.size() > 1 && word[0] == '-' && !std::isdigit(static_cast<unsigned char>(word[1]))) {
      const std::string flag = word.substr(0, word.find('='));
      if (flag == "--help" || flag == "-h" || flag == "--version") continue;
      const CLI::Option* o = find_flag(*cur, flag);
      if (!o) {
        const std::string near = nearest(flag, long_flags(*cur));
        return "unknown flag '" + flag + "' for '" + path + "'" +
               (near.empty() ? "" : " (did you mean " + near + "?)") + "; '" + path + " --help' lists its flags";
      }
      if (word.find('=') == std::string::npos && o->get_items_expected_min() > 0) ++i;  // its value
      continue;
    }
    const auto subs = cur->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty()) continue;  // a positional argument of this command
    const auto it = std::find_if(subs.begin(), subs.end(), [&](const CLI::App* s) { return s->check_name(word); });
    if (it != subs.end()) {
      cur = *it;
      path += " " + word;
      continue;
    }
    if (!cur->get_options([](const CLI::Option* o) { return o->get_positional(); }).empty()) continue;
    std::vector<std::string> names;
    for (const CLI::App* s : subs) names.push_back(s->get_name());
    const std::string near = nearest(word, names);
    return "unknown command '" + word + "' for '" + path + "'" +
           (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; commands: " + joined(names);
  }
  return std::nullopt;
}

std::vector<double> parse_list(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      throw UsageError(flag + ": '" + item +
                       "' is not a finite number (expected a comma-separated list such as 0.5,0.9,1,0.9,0.5)");
    }
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(flag + ": empty list (expected comma-separated numbers)");
  return out;
}

const std::atomic<bool>& stop_on_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  return g_stop_signalled;
}

}  // namespace heave::cli
