// heave-rig and heave-sim as separate processes over the emulated bus unix:@NAME, in lockstep with
// --wait-policy, driven over real LCM UDP multicast (ttl=0) inside a private network namespace of
// this test (user + net namespace: never the machine's real interfaces). Runs centering and a
// policy, then SIGTERM: heave-rig must stop safely, drive disabled, exit 0.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "heave/command_t.hpp"
#include "heave/common/can_bus.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/common/messages.hpp"
#include "heave/common/waveform.hpp"
#include "heave/policy_t.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
constexpr const char* kLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

bool write_file(const char* path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  return static_cast<bool>(f.flush());
}

// Enters a new user + network namespace (root inside, nothing outside), brings lo up and routes
// multicast over it. "" on success, else why not.
std::string enter_private_network() {
  const uid_t uid = getuid();
  const gid_t gid = getgid();
  if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) return std::string("unshare: ") + std::strerror(errno);
  if (!write_file("/proc/self/setgroups", "deny") ||
      !write_file("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1") ||
      !write_file("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1"))
    return "cannot write the namespace's uid/gid maps";
  if (std::system("ip link set lo up && ip route add 224.0.0.0/4 dev lo") != 0) return "ip link/route failed";
  return "";
}

struct Child {
  pid_t pid = -1;
  std::string log;
};

Child spawn(const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Child c;
  c.log = log;
  if (posix_spawn(&c.pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) c.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return c;
}

// Waits for the child to exit; its exit status, or -1 after the timeout (then it is killed).
int wait_exit(Child& c, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      c.pid = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(10ms);
  }
  kill(c.pid, SIGKILL);
  waitpid(c.pid, &status, 0);
  c.pid = -1;
  return -1;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Host {
  lcm::LCM lcm{kLcmUrl};
  heave::status_t status{};
  int statuses = 0;
  std::vector<heave::trial_t> trials;
  Host() {
    heave::lcm_subscribe<&Host::on_status>(lcm, "HEAVE_STATUS", this);
    heave::lcm_subscribe<&Host::on_trial>(lcm, "HEAVE_TRIAL", this);
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const heave::status_t* s) {
    status = *s;
    ++statuses;
  }
  void on_trial(const lcm::ReceiveBuffer*, const std::string&, const heave::trial_t* t) { trials.push_back(*t); }
  template <class Pred>
  bool until(Pred pred, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!pred()) {
      if (std::chrono::steady_clock::now() > end) return false;
      lcm.handleTimeout(10);
    }
    return true;
  }
  void command(std::int8_t c, std::int64_t seq) {
    const heave::command_t m = heave::make_command(7, seq, c);
    lcm.publish("HEAVE_COMMAND", &m);
  }
  void policy(std::int64_t seq) {
    const heave::policy_t p = heave::make_policy(7, seq, heave::Waveform::from_preset(heave::Preset::Sine, 1.0, 0.03));
    lcm.publish("HEAVE_POLICY", &p);
  }
};

// heave-sim is up once its hub accepts a connection.
bool wait_for_hub(const std::string& bus) {
  for (int i = 0; i < 500; ++i) {
    try {
      heave::can::open_bus(bus);
      return true;
    } catch (const std::exception&) {
      std::this_thread::sleep_for(10ms);
    }
  }
  return false;
}

TEST(RigSimProcesses, CentreRunAPolicyAndStopSafelyOnSigterm) {
  if (const std::string why = enter_private_network(); !why.empty())
    GTEST_SKIP() << "no private network namespace for LCM multicast (" << why << ")";
  const std::string bus = "unix:@heave-e2e-" + std::to_string(getpid());
  const std::string tmp = ::testing::TempDir();
  Child sim = spawn({HEAVE_SIM_EXE, "--bus", bus, "--seed", "3"}, tmp + "heave_sim_e2e.log");
  ASSERT_GT(sim.pid, 0);
  ASSERT_TRUE(wait_for_hub(bus)) << slurp(sim.log);
  Host host;
  ASSERT_TRUE(host.lcm.good());
  Child rig = spawn({HEAVE_RIG_EXE, "--config", HEAVE_RIG_CONFIG_FILE, "--bus", bus, "--lcm-url", kLcmUrl, "--clock",
                     "lockstep", "--wait-policy", "--no-mlock", "--allow-unsigned"},
                    tmp + "heave_rig_e2e.log");
  ASSERT_GT(rig.pid, 0);

  ASSERT_TRUE(host.until([&] { return host.statuses > 0; }, 10s)) << slurp(rig.log);
  host.command(heave::command_t::CENTER, 1);
  ASSERT_TRUE(host.until([&] { return host.status.state == heave::status_t::READY; }, 60s))
      << "state " << int(host.status.state) << " " << host.status.fault_message << "\n"
      << slurp(rig.log);

  host.policy(1);
  ASSERT_TRUE(host.until([&] { return host.status.pending_seq == 1; }, 10s)) << host.status.rejection;
  host.command(heave::command_t::START, 2);
  // --wait-policy: at each boundary the rig waits for the next policy. The host sends seq n+1 once
  // status shows seq n executing with nothing pending, so each policy runs exactly one period.
  std::int64_t last_sent = 1;
  ASSERT_TRUE(host.until(
      [&] {
        if (host.status.policy_seq == last_sent && host.status.pending_seq == -1) host.policy(++last_sent);
        return host.trials.size() >= 4;
      },
      20s))
      << "state " << int(host.status.state) << " ticks " << host.status.ticks << " policy " << host.status.policy_seq
      << " pending " << host.status.pending_seq << " trial_index " << host.status.trial_index << " rejection '"
      << host.status.rejection << "' fault " << host.status.fault_message << "\n"
      << slurp(rig.log);
  for (std::size_t i = 0; i < host.trials.size(); ++i) {
    const auto& t = host.trials[i];
    EXPECT_EQ(t.policy_seq, static_cast<std::int64_t>(i) + 1) << "each period runs the next policy in order";
    EXPECT_TRUE(std::isfinite(t.reward));
    EXPECT_EQ(t.flags & std::int32_t{heave::trial_t::POLICY_LATE}, 0) << "--wait-policy: never late";
    EXPECT_EQ(t.flags & std::int32_t{heave::trial_t::LOST_SAMPLES}, 0);
    if (i >= 2) {
      EXPECT_LE(t.tracking_rms_m, 0.02 * 0.03);
    }
  }

  kill(rig.pid, SIGTERM);
  const int rig_exit = wait_exit(rig, 30s);
  const std::string rig_log = slurp(rig.log);
  EXPECT_EQ(rig_exit, 0) << rig_log;
  EXPECT_NE(rig_log.find("drive disabled"), std::string::npos) << rig_log;
  kill(sim.pid, SIGTERM);
  EXPECT_EQ(wait_exit(sim, 10s), 0) << slurp(sim.log);
}

}  // namespace
