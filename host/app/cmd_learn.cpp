// heave learn: an online learning run against a rig (or heave-sim + heave-rig) over LCM.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "heave/auth/auth.hpp"
#include "heave/common/clock.hpp"
#include "heave/session/lcm_session.hpp"
#include "heave/session/progress.hpp"
#include "heave/session/run_directory.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int /*sig*/) { g_interrupted.store(true); }

struct LearnOptions {
  std::string config_path;
  std::string lcm_url;
  std::string out_dir;
  std::string resume_dir;
  std::string key_file;
  int flaps = 0;
  bool quiet = false;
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

void run_learn(const LearnOptions& o, int& exit_code) {
  using namespace heave::session;
  if (o.resume_dir.empty() && (o.config_path.empty() || o.out_dir.empty()))
    throw UsageError("give --config FILE and --out RUN_DIR for a new run, or --resume RUN_DIR to continue one");
  if (!o.resume_dir.empty() && !o.config_path.empty())
    throw UsageError("--resume continues with the config stored in the run directory; drop --config");
  std::unique_ptr<RunDirectory> dir;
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
      dir = RunDirectory::create(o.out_dir, cfg);
    } else {
      dir = RunDirectory::open_existing(o.resume_dir);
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
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const bool resuming = !o.resume_dir.empty();
  std::printf("heave learn: run %s, LCM %s%s\n", dir->path().c_str(), url.c_str(), resuming ? " (resume)" : "");
  std::fflush(stdout);
  const auto result = run_over_lcm(
      url, cfg.link,
      [&](RigPort& port) {
        return resuming ? Session::resume(*dir, port, &printer)
                        : std::make_unique<Session>(cfg, dir.get(), port, &printer);
      },
      g_interrupted);
  printer.finish();
  std::printf("heave learn: %s: %s\n", result.ok ? "finished" : "FAILED", result.outcome.c_str());
  if (result.malformed_messages > 0)
    std::printf("heave learn: %ld malformed messages ignored\n", result.malformed_messages);
  exit_code = result.ok ? 0 : 1;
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
  cmd->add_flag("--quiet", opt->quiet, "no progress lines");
  cmd->callback([opt, &exit_code] { run_learn(*opt, exit_code); });
}

}  // namespace heave::cli
