// heave: the host tool. Thin main: every subcommand lives in its own cmd_<name>.cpp.
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"heave - online learning of a heaving plate's flapping waveform (host tool)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("heave ") + HEAVE_VERSION);
  int exit_code = 0;
  heave::cli::add_waveform_command(app, exit_code);
  heave::cli::add_learn_command(app, exit_code);
  heave::cli::add_monitor_command(app, exit_code);
  heave::cli::add_demo_command(app, exit_code);
  heave::cli::add_plot_command(app, exit_code);
  heave::cli::add_sysid_command(app, exit_code);
  heave::cli::add_excite_command(app, exit_code);
  heave::cli::add_rig_status_command(app, exit_code);
  heave::cli::add_keygen_command(app, exit_code);
  heave::cli::add_simulate_command(app, exit_code);
  heave::cli::add_snr_command(app, exit_code);
  heave::cli::add_reshape_command(app, exit_code);
  heave::cli::add_reproduce_command(app, exit_code);
  heave::cli::add_evaluate_command(app, exit_code);
  heave::cli::add_bench_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help/--version print and succeed
    // A misspelt command or flag: name that word, not what CLI11 missed because of it.
    if (const auto why = heave::cli::explain_unknown_word(app, argc, argv)) {
      std::cerr << "heave: " << *why << "\n";
      return heave::exit_code::kUsage;
    }
    app.exit(e);
    return heave::exit_code::kUsage;  // every usage error is exit 2
  } catch (const heave::cli::UsageError& e) {
    std::cerr << "heave: " << e.what() << "\n";
    return heave::exit_code::kUsage;
  } catch (const heave::cli::PolicyInvalid& e) {
    std::cerr << "heave: " << e.what() << "\n";
    return heave::exit_code::kPolicyInvalid;
  } catch (const std::exception& e) {
    std::cerr << "heave: " << e.what() << "\n";
    return heave::exit_code::kFailure;
  }
  return exit_code;
}
