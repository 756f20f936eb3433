// heave learn: an online learning run against a rig (or heave-sim + heave-rig) over LCM.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "heave/auth/auth.hpp"
#include "heave/bench/model_prior.hpp"
#include "heave/common/clock.hpp"
#include "heave/monitor/monitor.hpp"
#include "heave/session/lcm_session.hpp"
#include "heave/session/progress.hpp"
#include "heave/session/run_directory.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

struct LearnOptions {
  std::string config_path;
  std::string lcm_url;
  std::string out_dir;
  std::string resume_dir;
  std::string key_file;
  std::string prior;  // --prior FITTED.toml (docs/design.md §6.5)
  int flaps = 0;
  bool quiet = false;
  std::string monitor;  // --monitor [ADDR]: heave monitor in-process (docs/monitor.md)
  bool monitor_allow_remote = false;
};

// Loads the signing key once to find a missing, unreadable or group/other-readable file early.
void check_key_file(const std::string& path) {
  if (path.empty()) return;
  try {
    (void)heave::auth::load_key_file(path);
  } catch (const heave::auth::AuthError& e) {
    throw UsageError(std::string("link.key_file / --key-file: ") + e.what());
  }
}

// --resume DIR [--flaps N]: false when the run is finished and N does not extend it (printed why).
// A run that never started resumes as a fresh start; --flaps N sets the budget to N flaps.
bool plan_resume(heave::session::RunDirectory& dir, int flaps) {
  const std::string name = dir.path().string();
  if (!dir.read_checkpoint()) {
    std::printf("heave learn: %s never sent a policy (no checkpoint.toml): starting it afresh with its config.toml\n",
                name.c_str());
    if (flaps > 0) dir.extend_budget(flaps);
    return true;
  }
  const std::int64_t done = dir.checkpoint_flaps();
  if (const auto end = dir.finished(); end && flaps <= end->flaps) {
    std::printf(
        "heave learn: %s is finished (%s after %lld flaps): nothing to resume; --flaps N with N > %lld "
        "extends its budget to N flaps\n",
        name.c_str(), end->outcome.c_str(), static_cast<long long>(end->flaps), static_cast<long long>(end->flaps));
    return false;
  }
  if (flaps > 0 && flaps <= done)
    throw UsageError("--flaps " + std::to_string(flaps) + ": " + name + " has run " + std::to_string(done) +
                     " flaps already (expected a budget above " + std::to_string(done) + ")");
  if (flaps > 0) dir.extend_budget(flaps);
  return true;
}

// [prior] / --prior (docs/design.md §6.5): the model is solved before the run directory exists, so a
// bad plant file stops the run before anything moves; config.toml then holds the solved prior.
std::optional<heave::bench::ModelPrior> solve_prior(const LearnOptions& o, heave::session::LearnConfig& cfg) {
  namespace fs = std::filesystem;
  if (!o.prior.empty()) {
    cfg.prior.path = fs::absolute(o.prior).string();
    cfg.prior.solved = false;  // the flag names a model to solve, whatever the config held
  } else if (!cfg.prior.path.empty() && fs::path(cfg.prior.path).is_relative()) {
    cfg.prior.path = (fs::absolute(o.config_path).parent_path() / cfg.prior.path).string();  // like key_file
  }
  if (cfg.prior.path.empty() || cfg.prior.solved) return std::nullopt;
  const auto t0 = std::chrono::steady_clock::now();
  auto prior = heave::bench::prior_from_file(cfg.prior.path, cfg);
  std::printf("heave learn: prior %s: the model's optimum %.4f (its start %.4f), %d + %d evaluations in %.1f s\n",
              cfg.prior.path.c_str(), prior.reward, prior.start_reward, prior.optimiser_evaluations,
              prior.difference_evaluations,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return prior;
}

void run_learn(const LearnOptions& o, int& exit_code) {
  using namespace heave::session;
  if (o.resume_dir.empty() && (o.config_path.empty() || o.out_dir.empty()))
    throw UsageError("give --config FILE and --out RUN_DIR for a new run, or --resume RUN_DIR to continue one");
  if (!o.resume_dir.empty() && !o.config_path.empty())
    throw UsageError("--resume continues with the config stored in the run directory; drop --config");
  if (!o.resume_dir.empty() && !o.prior.empty())
    throw UsageError(
        "--resume continues with the prior stored in the run directory (config.toml [prior]); drop --prior");
  std::unique_ptr<RunDirectory> dir;
  std::optional<heave::bench::ModelPrior> prior;
  try {
    if (o.resume_dir.empty()) {
      LearnConfig cfg = load_config(o.config_path);
      if (!o.lcm_url.empty()) cfg.link.lcm_url = o.lcm_url;
      if (o.flaps > 0) cfg.stop.max_flaps = o.flaps;
      if (cfg.run_id == 0) cfg.run_id = heave::clock::wall_us();
      namespace fs = std::filesystem;  // a relative key_file is next to the config, like the rig's
      if (!o.key_file.empty())
        cfg.link.key_file = fs::absolute(o.key_file).string();
      else if (!cfg.link.key_file.empty())
        cfg.link.key_file = (fs::absolute(o.config_path).parent_path() / cfg.link.key_file).string();
      check_key_file(cfg.link.key_file);  // a bad key stops here, before the run directory exists
      prior = solve_prior(o, cfg);
      dir = RunDirectory::create(o.out_dir, cfg);
      if (prior) dir->write_prior(heave::bench::to_toml(*prior, cfg.prior.path));
    } else {
      dir = RunDirectory::open_existing(o.resume_dir);
      if (!plan_resume(*dir, o.flaps)) return;  // finished: said so, the rig stays still
    }
  } catch (const ConfigError& e) {
    throw UsageError(e.what());
  } catch (const RunDirError& e) {
    throw UsageError(e.what());
  }
  LearnConfig cfg = dir->config();
  if (!o.key_file.empty()) cfg.link.key_file = std::filesystem::absolute(o.key_file).string();
  check_key_file(cfg.link.key_file);
  const std::string url = o.lcm_url.empty() ? cfg.link.lcm_url : o.lcm_url;
  ProgressPrinter printer(stderr, is_terminal(stderr), 50, o.quiet);
  std::unique_ptr<heave::monitor::Monitor> monitor;
  if (!o.monitor.empty()) {
    auto mo = heave::monitor::live_options(url, cfg);
    mo.listen = o.monitor;
    mo.allow_remote = o.monitor_allow_remote;
    try {
      monitor = std::make_unique<heave::monitor::Monitor>(std::move(mo));
    } catch (const heave::monitor::MonitorError& e) {
      throw UsageError(std::string("--monitor: ") + e.what());
    }
    std::printf("heave learn: monitor on %s\n", monitor->url().c_str());
  }
  const std::atomic<bool>& interrupted = stop_on_signals();
  // A run that never sent a policy has no checkpoint: its resume is a fresh start (docs/design.md §6.3).
  const bool resuming = !o.resume_dir.empty() && dir->read_checkpoint().has_value();
  std::printf("heave learn: run %s, LCM %s%s\n", dir->path().c_str(), url.c_str(), resuming ? " (resume)" : "");
  std::fflush(stdout);
  const auto result = run_over_lcm(
      url, cfg.link,
      [&](RigPort& port) {
        return resuming ? Session::resume(*dir, port, &printer)
                        : std::make_unique<Session>(cfg, dir.get(), port, &printer);
      },
      interrupted);
  printer.finish();
  std::printf("heave learn: %s: %s\n", result.ok ? "finished" : "FAILED", result.outcome.c_str());
  if (result.malformed_messages > 0)
    std::printf("heave learn: %ld malformed messages ignored\n", result.malformed_messages);
  if (result.raw_lost > 0)
    std::printf("heave learn: %lld raw samples never arrived (gaps in HEAVE_RAW's tick counter)\n",
                static_cast<long long>(result.raw_lost));
  // Ended by its budget or convergence: a later --resume says so instead of moving the rig.
  if (result.ok && !interrupted.load()) dir->mark_finished({result.outcome, dir->checkpoint_flaps()});
  // The README's table: a start policy the rig refuses is exit 3, as in heave waveform / simulate.
  const bool rejected = result.outcome.rfind("the rig rejected the start policy", 0) == 0;
  exit_code = result.ok  ? heave::exit_code::kSuccess
              : rejected ? heave::exit_code::kPolicyInvalid
                         : heave::exit_code::kFailure;
}

}  // namespace

void add_learn_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<LearnOptions>();
  CLI::App* cmd = app.add_subcommand("learn", "Learn a flapping waveform online against a rig over LCM");
  cmd->add_option("--config", opt->config_path, "learn config (TOML, see host/config/learn.toml)");
  cmd->add_option("--lcm-url", opt->lcm_url, "LCM URL (default: the config's link.lcm_url)");
  cmd->add_option("--out", opt->out_dir, "new run directory to write");
  cmd->add_option("--resume", opt->resume_dir, "continue the run in this directory");
  cmd->add_option("--flaps", opt->flaps, "flap budget (overrides stop.max_flaps)")->check(CLI::PositiveNumber);
  cmd->add_option("--key-file", opt->key_file,
                  "HMAC-SHA256 key (hex, mode 600) to sign policies/commands with (the rig's link.key_file)");
  cmd->add_option("--prior", opt->prior,
                  "a fitted plant file (heave sysid --out): start from the model's noise-free optimum and reshape "
                  "from its gradient and curvature (learn.toml [prior], docs/design.md §6.5)");
  cmd->add_flag("--quiet", opt->quiet, "no progress lines");
  cmd->add_option("--monitor", opt->monitor, "serve heave monitor's page in-process on ADDR (default 127.0.0.1:8080)")
      ->expected(0, 1)
      ->default_str(heave::monitor::kDefaultListen);
  cmd->add_flag("--monitor-allow-remote", opt->monitor_allow_remote,
                "let --monitor bind a non-loopback address (the page has no authentication)");
  cmd->callback([opt, &exit_code] { run_learn(*opt, exit_code); });
}

}  // namespace heave::cli
