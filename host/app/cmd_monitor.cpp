// heave monitor: the run live in a browser, or a run directory replayed (docs/monitor.md).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include "heave/monitor/monitor.hpp"
#include "heave/session/config.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_monitor_signal(int /*sig*/) { g_stop.store(true); }

struct MonitorCmdOptions {
  std::string lcm_url;
  std::string run_dir;
  std::string listen = heave::monitor::kDefaultListen;
  std::string config_path;
  bool allow_remote = false;
  std::int64_t flaps = 0;
};

heave::monitor::MonitorOptions to_options(const MonitorCmdOptions& o) {
  using heave::monitor::MonitorOptions;
  if (o.lcm_url.empty() == o.run_dir.empty())
    throw UsageError("give --lcm-url URL to watch a run live, or --run RUN_DIR to replay one (not both)");
  try {  // the address first: nothing is read before it is known to be allowed
    if (!heave::monitor::parse_listen(o.listen).loopback && !o.allow_remote)
      throw UsageError("--listen " + o.listen +
                       " is not a loopback address: the page has no authentication; add --allow-remote to bind it "
                       "anyway");
  } catch (const heave::monitor::MonitorError& e) {
    throw UsageError(std::string("--listen: ") + e.what());
  }
  if (!o.run_dir.empty() && !o.config_path.empty())
    throw UsageError("--run reads the run's own config.toml; drop --config");
  MonitorOptions m;
  try {
    if (!o.run_dir.empty()) {
      m.run_dir = o.run_dir;
      heave::monitor::read_run_settings(m.run_dir, m);
      m.settings.source = "run " + o.run_dir;
    } else {  // with --config, the run's budget, priming and channels
      m = heave::monitor::live_options(o.lcm_url, o.config_path.empty() ? heave::session::LearnConfig{}
                                                                        : heave::session::load_config(o.config_path));
      if (o.config_path.empty()) m.settings.budget_flaps = 0;  // unknown: the page shows no remaining
    }
    m.listen = o.listen;
    m.allow_remote = o.allow_remote;
    if (o.flaps > 0) m.settings.budget_flaps = o.flaps;
  } catch (const heave::session::ConfigError& e) {
    throw UsageError(e.what());
  } catch (const heave::monitor::MonitorError& e) {
    throw UsageError(e.what());
  }
  return m;
}

void run_monitor(const MonitorCmdOptions& o) {
  heave::monitor::MonitorOptions options = to_options(o);
  if (!heave::monitor::parse_listen(options.listen).loopback && !options.allow_remote)
    throw UsageError(
        "--listen " + options.listen +
        " is not a loopback address: the page has no authentication; add --allow-remote to bind it anyway");
  std::signal(SIGINT, on_monitor_signal);
  std::signal(SIGTERM, on_monitor_signal);
  std::unique_ptr<heave::monitor::Monitor> started;
  try {
    started = std::make_unique<heave::monitor::Monitor>(std::move(options));
  } catch (const heave::monitor::MonitorError& e) {
    throw UsageError(e.what());  // the address, the URL or the run directory given
  }
  heave::monitor::Monitor& monitor = *started;
  std::printf("heave monitor: serving %s (%s)\n", monitor.url().c_str(),
              o.run_dir.empty() ? ("LCM " + o.lcm_url).c_str() : ("replay of " + o.run_dir).c_str());
  std::fflush(stdout);
  while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  monitor.stop();
  const auto c = monitor.counts();
  std::printf("heave monitor: stopped after %lld flaps (%lld priming), %lld page connections\n",
              static_cast<long long>(c.flaps), static_cast<long long>(c.priming_flaps),
              static_cast<long long>(monitor.clients_served()));
}

}  // namespace

void add_monitor_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<MonitorCmdOptions>();
  CLI::App* cmd = app.add_subcommand("monitor", "Watch a learning run live in a browser, or replay a run directory");
  cmd->add_option("--lcm-url", opt->lcm_url, "LCM URL to watch (e.g. udpm://239.255.76.67:7667?ttl=0)");
  cmd->add_option("--run", opt->run_dir,
                  "replay this run directory's events.lcmlog instead (and follow it while it grows)");
  cmd->add_option("--listen", opt->listen, "HOST:PORT to serve the page on (port 0: any free one)")
      ->capture_default_str();
  cmd->add_flag("--allow-remote", opt->allow_remote, "allow a non-loopback --listen (the page has no authentication)");
  cmd->add_option("--config", opt->config_path, "the run's learn config (live: its budget, priming and channels)");
  cmd->add_option("--flaps", opt->flaps, "the run's flap budget (overrides the config's)")->check(CLI::PositiveNumber);
  cmd->callback([opt, &exit_code] {
    run_monitor(*opt);
    exit_code = 0;
  });
}

}  // namespace heave::cli
