// heave rig-status: wait for a HEAVE_STATUS from a rig over LCM and print its state and version.
// heave-deploy (scripts/deploy.sh) uses it before installing, to refuse while the rig is RUNNING,
// and after, to confirm the new version came up. Exit 0: a status was heard (and matched
// --expect-version); 4: none within --timeout; 1: LCM could not be opened; bad options: CLI11 usage exit.
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include "heave/common/error.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/status_t.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

struct RigStatusOptions {
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string channel = "HEAVE_STATUS";
  double timeout_s = 5.0;
  std::string expect_version;
};

const char* state_name(int state) {
  switch (state) {
    case status_t::IDLE:
      return "IDLE";
    case status_t::CENTERING:
      return "CENTERING";
    case status_t::READY:
      return "READY";
    case status_t::RUNNING:
      return "RUNNING";
    case status_t::STOPPING:
      return "STOPPING";
    case status_t::FAULT:
      return "FAULT";
    case status_t::ESTOP:
      return "ESTOP";
    default:
      return "UNKNOWN";
  }
}

// One key=value per line, so a shell script can pick fields with grep/sed without eval.
void print_status(const status_t& s) {
  std::cout << "state=" << state_name(s.state) << "\n"
            << "version=" << s.version << "\n"
            << "fault_code=" << s.fault_code << "\n"
            << "fault_message=" << s.fault_message << "\n"
            << "run_id=" << s.run_id << "\n"
            << "policy_seq=" << s.policy_seq << "\n"
            << "ticks=" << s.ticks << "\n"
            << "deadline_misses=" << s.deadline_misses << "\n";
}

// Keeps the first status (whose version contains `expect`, when given). LCM 1.3.1 subscribes
// member functions only, hence the class.
class StatusCatcher {
 public:
  explicit StatusCatcher(std::string expect) : expect_(std::move(expect)) {}
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const status_t* msg) {
    if (!heard_ && (expect_.empty() || msg->version.find(expect_) != std::string::npos)) heard_ = *msg;
  }
  const std::optional<status_t>& heard() const { return heard_; }

 private:
  std::string expect_;
  std::optional<status_t> heard_;
};

// Waits for the first matching status until the deadline.
std::optional<status_t> wait_for_status(const RigStatusOptions& o) {
  lcm::LCM lcm(o.lcm_url);
  if (!lcm.good())
    throw heave::Error("cannot open LCM at '" + o.lcm_url + "' (expected a URL like udpm://239.255.76.67:7667?ttl=1)");
  StatusCatcher catcher(o.expect_version);
  lcm::Subscription* sub = heave::lcm_subscribe<&StatusCatcher::on_status>(lcm, o.channel, &catcher);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout_s);
  while (!catcher.heard()) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    if (lcm.handleTimeout(static_cast<int>(left.count())) < 0) throw heave::Error("LCM receive failed");
  }
  lcm.unsubscribe(sub);
  return catcher.heard();
}

}  // namespace

void add_rig_status_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RigStatusOptions>();
  CLI::App* cmd = app.add_subcommand("rig-status", "wait for the rig's HEAVE_STATUS over LCM; print state and version");
  cmd->add_option("--lcm-url", opt->lcm_url, "LCM URL the rig publishes on")->capture_default_str();
  cmd->add_option("--channel", opt->channel, "status channel")->capture_default_str();
  cmd->add_option("--timeout", opt->timeout_s, "seconds to wait for a status [s]")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  cmd->add_option("--expect-version", opt->expect_version,
                  "wait for a status whose version contains this text (e.g. the revision just deployed)");
  cmd->callback([opt, &exit_code] {
    const std::optional<status_t> s = wait_for_status(*opt);
    if (!s) {
      std::cerr << "heave rig-status: no " << opt->channel << " on " << opt->lcm_url << " within " << opt->timeout_s
                << " s" << (opt->expect_version.empty() ? "" : " with version containing '" + opt->expect_version + "'")
                << "\n";
      exit_code = 4;
      return;
    }
    print_status(*s);
  });
}

}  // namespace heave::cli
