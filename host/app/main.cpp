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
  heave::cli::add_demo_command(app, exit_code);
  heave::cli::add_plot_command(app, exit_code);
  heave::cli::add_rig_status_command(app, exit_code);
  heave::cli::add_simulate_command(app, exit_code);
  heave::cli::add_snr_command(app, exit_code);
  heave::cli::add_reshape_command(app, exit_code);
  heave::cli::add_evaluate_command(app, exit_code);
  heave::cli::add_bench_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help/--version print and succeed; every usage error is exit 2
  } catch (const heave::cli::UsageError& e) {
    std::cerr << "heave: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "heave: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
