// The heave CLI's subcommands: each file cmd_<name>.cpp registers one on the app. main.cpp is thin.
// A command's callback throws heave::cli::UsageError for bad input (exit 2), PolicyInvalid for a
// policy beyond the rig's limits (exit 3) and anything else derived from std::exception for a
// failure (exit 1); it sets `exit_code` for other outcomes. The codes: heave/common/exit_code.hpp.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "heave/common/error.hpp"
#include "heave/common/exit_code.hpp"

namespace heave::cli {

class UsageError : public heave::Error {
 public:
  using heave::Error::Error;
};

// The policy breaks the rig's limits, by the host's check or the rig's own (exit 3).
class PolicyInvalid : public heave::Error {
 public:
  using heave::Error::Error;
};

// --seed on every command: a whole number 0 .. 2^64-1. CLI11 alone wraps "-1" to 2^64-1.
CLI::Option* add_seed_option(CLI::App* cmd, std::uint64_t& seed, const std::string& what);

// For a parse error CLI11 words after the fact ("A subcommand is required" for a misspelt command,
// "--x is required" for a misspelt --x): the word in argv that is no command or flag of the
// (sub)command it was given to, and the nearest that is. Empty when every word is known.
std::optional<std::string> explain_unknown_word(const CLI::App& app, int argc, const char* const* argv);

// SIGINT and SIGTERM from now on set the returned flag instead of ending the process: the LCM
// commands (learn, excite) poll it, stop the rig and flush the run (docs/faults.md).
const std::atomic<bool>& stop_on_signals();

// Parses "a,b,c" into doubles; throws UsageError naming the flag on anything that is not a number.
std::vector<double> parse_list(const std::string& text, const std::string& flag);

void add_waveform_command(CLI::App& app, int& exit_code);
void add_learn_command(CLI::App& app, int& exit_code);          // cmd_learn.cpp (e2e)
void add_demo_command(CLI::App& app, int& exit_code);           // cmd_demo.cpp (e2e)
void add_monitor_command(CLI::App& app, int& exit_code);        // cmd_monitor.cpp (browser)
void add_plot_command(CLI::App& app, int& exit_code);           // cmd_plot.cpp (e2e)
void add_sysid_command(CLI::App& app, int& exit_code);          // cmd_sysid.cpp (sysid)
void add_excite_command(CLI::App& app, int& exit_code);         // cmd_excite.cpp (sysid)
void add_rig_status_command(CLI::App& app, int& exit_code);     // cmd_deploy.cpp (deploy)
void add_keygen_command(CLI::App& app, int& exit_code);         // cmd_keygen.cpp (hardening)
void add_simulate_command(CLI::App& app, int& exit_code);       // cmd_simulate.cpp (sim)
void add_snr_command(CLI::App& app, int& exit_code);            // cmd_snr.cpp (host-learning)
void add_reshape_command(CLI::App& app, int& exit_code);        // cmd_reshape.cpp (host-learning)
void add_reproduce_command(CLI::App& app, int& exit_code);      // cmd_reproduce.cpp (docs/reproduce.md)
void add_evaluate_command(CLI::App& app, int& exit_code);       // cmd_evaluate.cpp (benchmarks)
void add_bench_command(CLI::App& app, int& exit_code);          // cmd_bench.cpp (benchmarks)
void add_bench_fig44_command(CLI::App& bench, int& exit_code);  // cmd_bench_fig44.cpp (thesis Fig. 4-4)

}  // namespace heave::cli
