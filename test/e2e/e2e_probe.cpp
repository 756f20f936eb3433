// heave_e2e_probe: the third party of test/e2e/three_process_test.sh, speaking real LCM.
//   bad-policies  plays the host against heave-rig + heave-sim: centre, run one good policy, then
//                 publish on HEAVE_POLICY random bytes, a wrong fingerprint, non-finite knots, knots
//                 beyond travel, a stale seq and an oversized message; each must be rejected with
//                 its reason in HEAVE_STATUS while the good policy keeps running.
//   watch         listens to HEAVE_STATUS/HEAVE_TRIAL until the rig reaches a state with a fault code
//                 and holds it (e.g. READY + HOST_WATCHDOG after the host died), printing what it saw.
//   forge         another sender on the LCM network: once a trial names the host's run and seq, one
//                 unsigned HEAVE_POLICY of that run with a seq far above (valid knots), then what the
//                 rig made of it (docs/hardening.md, "A rig without a key").
//   check-run     reads a run directory's events.lcmlog with LCM's own log reader and its CSVs:
//                 policy seqs continuous, no trial lost or counted twice, reward improved.
//   check-raw     a run directory's raw samples: consecutive ticks over a span of rig time, the
//                 last part at rest (e2e_probe_raw.hpp).
// Exit 0 when the check holds, 1 with the reason on stderr when not, 2 for bad usage.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <toml++/toml.h>

#include "heave/command_t.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/common/messages.hpp"
#include "heave/common/waveform.hpp"
#include "heave/policy_t.hpp"
#include "heave/sim/plant.hpp"
#include "heave/sim/prescribed_run.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

#include "e2e_probe_raw.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using heave::status_t;
using heave::trial_t;

using heave::e2e::Failure;

const char* state_name(int s) {
  static const char* names[] = {"IDLE", "CENTERING", "READY", "RUNNING", "STOPPING", "FAULT", "ESTOP"};
  return s >= 0 && s <= 6 ? names[s] : "?";
}

int parse_state(const std::string& s) {
  for (int i = 0; i <= 6; ++i)
    if (s == state_name(i)) return i;
  throw CLI::ValidationError("--state",
                             "'" + s + "' (expected IDLE, CENTERING, READY, RUNNING, STOPPING, FAULT or ESTOP)");
}

// A host on the rig's LCM channels: the latest status, every trial, heartbeats while waiting.
class Host {
 public:
  explicit Host(const std::string& url) : lcm_(url) {
    if (!lcm_.good()) throw Failure("cannot open LCM at " + url);
    heave::lcm_subscribe<&Host::on_status>(lcm_, "HEAVE_STATUS", this);
    heave::lcm_subscribe<&Host::on_trial>(lcm_, "HEAVE_TRIAL", this);
  }
  const status_t& status() const { return status_; }
  long statuses() const { return statuses_; }
  const std::vector<trial_t>& trials() const { return trials_; }
  void set_heartbeat(bool on) { heartbeat_ = on; }
  std::function<void(const status_t&, const status_t&)> on_change;  // (old, new) on a state change

  // Handles messages until pred() holds; throws Failure naming `what` after timeout_s.
  void until(const std::function<bool()>& pred, double timeout_s, const std::string& what) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (!pred()) {
      if (Clock::now() > end)
        throw Failure("timed out after " + std::to_string(timeout_s) + " s waiting for " + what + "; rig state " +
                      state_name(status_.state) + ", fault " + std::to_string(status_.fault_code) + " '" +
                      status_.fault_message + "', rejection '" + status_.rejection + "'");
      lcm_.handleTimeout(5);
      if (heartbeat_ && Clock::now() >= next_heartbeat_) {
        command(heave::command_t::HEARTBEAT);
        next_heartbeat_ = Clock::now() + std::chrono::milliseconds(20);
      }
    }
  }
  void command(std::int8_t c) {
    const heave::command_t m = heave::make_command(kRunId, ++command_seq_, c);
    lcm_.publish("HEAVE_COMMAND", &m);
  }
  void publish_policy(const heave::policy_t& p) { lcm_.publish("HEAVE_POLICY", &p); }
  void publish_bytes(const std::vector<std::uint8_t>& b) {
    lcm_.publish("HEAVE_POLICY", b.data(), static_cast<unsigned>(b.size()));
  }

  static constexpr std::int64_t kRunId = 4242;

 private:
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const status_t* s) {
    if (statuses_ > 0 && s->state != status_.state && on_change) on_change(status_, *s);
    status_ = *s;
    ++statuses_;
  }
  void on_trial(const lcm::ReceiveBuffer*, const std::string&, const trial_t* t) { trials_.push_back(*t); }

  lcm::LCM lcm_;
  status_t status_{};
  long statuses_ = 0;
  std::vector<trial_t> trials_;
  bool heartbeat_ = false;
  std::int64_t command_seq_ = 0;
  Clock::time_point next_heartbeat_ = Clock::now();
};

heave::policy_t sine_policy(std::int64_t seq, double amplitude_m) {
  return heave::make_policy(Host::kRunId, seq, heave::Waveform::from_preset(heave::Preset::Sine, 1.0, amplitude_m));
}

std::vector<std::uint8_t> encode(const heave::policy_t& p) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(p.getEncodedSize()));
  p.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

std::string hex64(std::int64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

struct BadCase {
  std::string name;
  std::vector<std::uint8_t> bytes;
  std::string expect;  // a phrase the rejection must contain
};

std::vector<BadCase> bad_cases(std::int64_t running_seq) {
  std::vector<BadCase> cases;
  std::mt19937_64 rng(20261215);
  std::vector<std::uint8_t> noise(96);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  std::int64_t noise_hash = 0;
  for (int i = 0; i < 8; ++i) noise_hash = (noise_hash << 8) | noise[static_cast<std::size_t>(i)];
  cases.push_back({"random bytes", noise, "fingerprint " + hex64(noise_hash)});

  heave::command_t cmd{};  // a well-formed message of another type on the policy channel
  cmd.run_id = Host::kRunId;
  cmd.seq = 1;
  cmd.command = heave::command_t::START;
  std::vector<std::uint8_t> wrong(static_cast<std::size_t>(cmd.getEncodedSize()));
  cmd.encode(wrong.data(), 0, static_cast<int>(wrong.size()));
  cases.push_back({"wrong fingerprint", wrong, "fingerprint " + hex64(heave::command_t::getHash())});

  heave::policy_t nan = sine_policy(running_seq + 100, 0.05);
  nan.params[2] = std::numeric_limits<double>::quiet_NaN();
  cases.push_back({"non-finite knots", encode(nan), "must be a finite number"});

  heave::policy_t far = sine_policy(running_seq + 101, 0.08);  // peak |z| beyond the yoke's travel
  cases.push_back({"knots beyond travel", encode(far), "yoke's travel"});

  cases.push_back({"stale seq", encode(sine_policy(running_seq, 0.05)), "stale or a duplicate"});

  heave::policy_t big = sine_policy(running_seq + 102, 0.05);
  big.num_params = 8000;  // 64 kB: far past any real policy
  big.params.assign(8000, 0.5);
  cases.push_back({"oversized message", encode(big), "exceeds the limit"});
  return cases;
}

int bad_policies(const std::string& url, double timeout_s) {
  Host host(url);
  host.until([&] { return host.statuses() > 0; }, timeout_s, "the rig's first HEAVE_STATUS");
  host.set_heartbeat(true);
  host.command(heave::command_t::CENTER);
  host.until([&] { return host.status().state == status_t::READY; }, timeout_s, "READY after CENTER");
  host.publish_policy(sine_policy(1, 0.05));
  host.until([&] { return host.status().pending_seq == 1; }, timeout_s, "policy seq 1 pending");
  host.command(heave::command_t::START);
  host.until([&] { return host.trials().size() >= 2; }, timeout_s, "two trials of policy seq 1");
  // Lockstep flaps outrun the status rate (wall clock): the status naming seq 1 may come after them.
  host.until([&] { return host.status().policy_seq == 1; }, timeout_s, "a HEAVE_STATUS of the rig running seq 1");
  const std::int64_t running = host.status().policy_seq;
  if (running != 1) throw Failure("the rig runs seq " + std::to_string(running) + ", expected 1");

  for (const BadCase& c : bad_cases(running)) {
    host.publish_bytes(c.bytes);
    std::string reason;  // as the status showed it: the next accepted heartbeat may hide a link-level one
    host.until(
        [&] {
          if (host.status().rejection.find(c.expect) == std::string::npos) return false;
          reason = host.status().rejection;
          return true;
        },
        timeout_s, c.name + " to be rejected with '" + c.expect + "'");
    const std::size_t seen = host.trials().size();
    host.until([&] { return host.trials().size() >= seen + 1; }, timeout_s, "a trial after " + c.name);
    const status_t& s = host.status();
    if (s.state != status_t::RUNNING || s.policy_seq != running)
      throw Failure("after " + c.name + " the rig is " + state_name(s.state) + " running seq " +
                    std::to_string(s.policy_seq) + " (expected RUNNING seq " + std::to_string(running) + ")");
    std::printf("rejected %-20s (%zu bytes): %s\n", c.name.c_str(), c.bytes.size(), reason.c_str());
  }
  for (const trial_t& t : host.trials())
    if (t.policy_seq != running)
      throw Failure("a period ran policy seq " + std::to_string(t.policy_seq) + " while only seq 1 was valid");
  std::printf("the rig ran policy seq %lld through all %zu trials\n", static_cast<long long>(running),
              host.trials().size());

  // Still listening: the next valid policy is taken at the next boundary.
  host.publish_policy(sine_policy(running + 1, 0.05));
  host.until([&] { return !host.trials().empty() && host.trials().back().policy_seq == running + 1; }, timeout_s,
             "the next valid policy to run");
  host.command(heave::command_t::STOP);
  host.until([&] { return host.status().state == status_t::READY; }, timeout_s, "READY after STOP");
  std::printf("valid policy seq %lld ran after the bad ones; stopped cleanly\n", static_cast<long long>(running + 1));
  return 0;
}

// Publishes one forged policy into the host's run and reports, from the statuses, whether the rig
// took it (pending or running) or refused it (its rejection).
int forge(const std::string& url, std::int64_t seq_offset, double timeout_s) {
  Host host(url);
  host.until([&] { return !host.trials().empty() && host.trials().back().policy_seq > 0; }, timeout_s,
             "a trial of the host's run");
  const trial_t t = host.trials().back();
  const std::int64_t seq = t.policy_seq + seq_offset;
  const heave::Waveform w = heave::Waveform::from_preset(heave::Preset::Sine, t.period_s, 0.03);
  host.publish_policy(heave::make_policy(t.run_id, seq, w));
  std::printf("forged: HEAVE_POLICY run %lld seq %lld (the host's trial named seq %lld)\n",
              static_cast<long long>(t.run_id), static_cast<long long>(seq), static_cast<long long>(t.policy_seq));
  bool taken = false, refused = false;
  host.until(
      [&] {
        const status_t& s = host.status();
        // The status' rejection field also carries the rig's notes on policies it accepted ("policy
        // seq N accepted; gap: ..."), which may be all a status shows of a policy the host replaced.
        const bool named = s.rejection.find("seq " + std::to_string(seq) + " ") != std::string::npos;
        const bool noted_accepted = named && s.rejection.find(" accepted") != std::string::npos;
        taken = s.pending_seq == seq || s.policy_seq == seq || noted_accepted;
        refused = named && !noted_accepted;
        return taken || refused;
      },
      timeout_s, "the rig's answer to the forged policy");
  std::printf("rig %s the forged policy%s%s\n", taken ? "TOOK" : "refused", refused ? ": " : "",
              refused ? host.status().rejection.c_str() : "");
  return 0;
}

struct WatchOptions {
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  std::string state;
  int fault = 0;
  double hold_s = 0.5, timeout_s = 60.0, max_z_m = -1.0;
};

// Waits for `state` with `fault` held for hold_s; prints the transitions and the trials seen.
int watch(const WatchOptions& o) {
  const int want = parse_state(o.state);
  Host host(o.url);
  host.on_change = [](const status_t& a, const status_t& b) {
    std::printf("state %s -> %s  fault %d '%s'  z %.4f m  trial_index %lld\n", state_name(a.state), state_name(b.state),
                b.fault_code, b.fault_message.c_str(), b.z_m, static_cast<long long>(b.trial_index));
    std::fflush(stdout);
  };
  host.until([&] { return host.statuses() > 0; }, o.timeout_s, "the rig's first HEAVE_STATUS");
  std::printf("watching: rig %s, trial_index %lld\n", state_name(host.status().state),
              static_cast<long long>(host.status().trial_index));
  const auto holds = [&] {
    const status_t& s = host.status();
    return s.state == want && s.fault_code == o.fault && (o.max_z_m < 0 || std::abs(s.z_m) <= o.max_z_m);
  };
  Clock::time_point since{};
  bool holding = false;
  host.until(
      [&] {
        if (!holds()) return holding = false;
        if (!holding) since = Clock::now(), holding = true;
        return std::chrono::duration<double>(Clock::now() - since).count() >= o.hold_s;
      },
      o.timeout_s,
      std::string(o.state) + " with fault " + std::to_string(o.fault) + " held " + std::to_string(o.hold_s) + " s");
  const status_t& s = host.status();
  std::printf("held %s fault %d '%s' for %.1f s at z %.4f m, torque %.3f N m, trial_index %lld\n", o.state.c_str(),
              s.fault_code, s.fault_message.c_str(), o.hold_s, s.z_m, s.torque_Nm,
              static_cast<long long>(s.trial_index));
  for (const trial_t& t : host.trials())
    std::printf("trial %lld seq %lld flags %d reward %.4f\n", static_cast<long long>(t.trial_index),
                static_cast<long long>(t.policy_seq), t.flags, t.reward);
  if (!host.trials().empty() && host.trials().back().trial_index + 1 != s.trial_index)
    throw Failure("the rig counts " + std::to_string(s.trial_index) + " periods but its last trial was index " +
                  std::to_string(host.trials().back().trial_index) + ": a period ended without its trial");
  return 0;
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Failure("cannot read " + path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

double mean(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double s = 0.0;
  for (std::size_t i = from; i < to; ++i) s += v[i];
  return s / static_cast<double>(to - from);
}

double standard_error(const std::vector<double>& v, std::size_t from, std::size_t to) {
  const double m = mean(v, from, to);
  double ss = 0.0;
  for (std::size_t i = from; i < to; ++i) ss += (v[i] - m) * (v[i] - m);
  const double n = static_cast<double>(to - from);
  return std::sqrt(ss / (n - 1.0) / n);
}

struct CheckOptions {
  std::string run_dir;
  long min_flaps = 0;
  std::size_t window = 50;
  double min_gain_pct = -1.0;  // >= 0: the final mean must beat the start by this, noise-free
  std::string wing = "rigid";
};

// The learner's final mean against the start shape, each measured on the plant without noise (z
// prescribed, steady state): the trial rewards themselves carry exploration, turbulence and the
// wing's spin-up over the first flaps, so they understate what was learnt.
void check_noise_free_gain(const CheckOptions& o, const std::vector<std::vector<std::string>>& trial_rows) {
  const auto wing = heave::sim::parse_wing(o.wing);
  if (!wing) throw Failure("unknown wing '" + o.wing + "' (expected rigid, rubber or pitching)");
  toml::table cfg;
  try {
    cfg = toml::parse_file(o.run_dir + "/config.toml");
  } catch (const toml::parse_error& e) {
    throw Failure(o.run_dir + "/config.toml: " + std::string(e.description()));
  }
  const double period_s = cfg["policy"]["period_s"].value_or(0.0),
               amplitude_m = cfg["policy"]["amplitude_m"].value_or(0.0);
  const toml::array* start = cfg["policy"]["params"].as_array();
  if (!start || start->size() != 5 || trial_rows.empty() || trial_rows.back().size() < 17)
    throw Failure("config.toml has no policy.params of 5, or trials.csv has no mean columns");
  heave::Waveform::Params p0{}, pf{};
  for (std::size_t i = 0; i < 5; ++i) {
    p0[i] = (*start)[i].value_or(0.0);
    pf[i] = std::stod(trial_rows.back()[12 + i]);  // mean1..mean5
  }
  const auto config = heave::sim::PlantConfig::for_wing(*wing);
  const double r0 = heave::sim::steady_reward(config, heave::Waveform(p0, period_s, amplitude_m), 10, 4);
  const double rf = heave::sim::steady_reward(config, heave::Waveform(pf, period_s, amplitude_m), 10, 4);
  std::printf("noise-free reward: start %.4f, final mean %.4f (%+.1f %%)\n", r0, rf, 100.0 * (rf - r0) / r0);
  if (!(rf >= r0 * (1.0 + o.min_gain_pct / 100.0)))
    throw Failure("the final mean gained less than " + std::to_string(o.min_gain_pct) + " % over the start");
}

// The run directory's promises: seqs continuous, every logged flap in flaps.csv once, trials 1..N,
// no policy told twice; with --min-gain, the learnt mean clearly better than the start.
int check_run(const CheckOptions& o) {
  lcm::LogFile log(o.run_dir + "/events.lcmlog", "r");
  if (!log.good()) throw Failure("LCM cannot open " + o.run_dir + "/events.lcmlog");
  std::vector<std::int64_t> seqs;
  std::set<std::pair<std::int64_t, std::int64_t>> flaps_seen;  // (utime, trial_index)
  long flaps = 0, other = 0;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == "HEAVE_POLICY") {
      heave::policy_t p;
      if (p.decode(e->data, 0, static_cast<int>(e->datalen)) < 0) throw Failure("undecodable HEAVE_POLICY in the log");
      seqs.push_back(p.seq);
    } else if (e->channel == "HEAVE_TRIAL") {
      trial_t t;
      if (t.decode(e->data, 0, static_cast<int>(e->datalen)) < 0) throw Failure("undecodable HEAVE_TRIAL in the log");
      if (!flaps_seen.insert({t.utime, t.trial_index}).second)
        throw Failure("trial index " + std::to_string(t.trial_index) + " is in the log twice");
      ++flaps;
    } else {
      ++other;
    }
  }
  for (std::size_t i = 1; i < seqs.size(); ++i)
    if (seqs[i] != seqs[i - 1] + 1)
      throw Failure("policy seqs jump from " + std::to_string(seqs[i - 1]) + " to " + std::to_string(seqs[i]));
  if (flaps < o.min_flaps)
    throw Failure("only " + std::to_string(flaps) + " flaps in the log, expected " + std::to_string(o.min_flaps));
  const auto flap_rows = read_csv(o.run_dir + "/flaps.csv");
  if (static_cast<long>(flap_rows.size()) != flaps)
    throw Failure("flaps.csv has " + std::to_string(flap_rows.size()) + " rows for " + std::to_string(flaps) +
                  " logged flaps");
  const auto trial_rows = read_csv(o.run_dir + "/trials.csv");
  std::set<std::string> told;
  std::vector<double> rewards;
  for (std::size_t i = 0; i < trial_rows.size(); ++i) {
    const auto& r = trial_rows[i];
    if (r.size() < 4 || r[0] != std::to_string(i + 1))
      throw Failure("trials.csv row " + std::to_string(i + 1) + " is not trial " + std::to_string(i + 1));
    if (!told.insert(r[2]).second) throw Failure("policy seq " + r[2] + " was told to the learner twice");
    rewards.push_back(std::stod(r[3]));
  }
  std::printf(
      "log: %zu policies, seqs %lld..%lld continuous; %ld flaps, each once; %ld other events; "
      "%zu trials told once each\n",
      seqs.size(), seqs.empty() ? 0LL : static_cast<long long>(seqs.front()),
      seqs.empty() ? 0LL : static_cast<long long>(seqs.back()), flaps, other, rewards.size());
  if (o.min_gain_pct < 0.0) return 0;
  if (rewards.size() >= 2 * o.window) {
    const std::size_t n = rewards.size(), w = o.window;
    const double first = mean(rewards, 0, w), last = mean(rewards, n - w, n);
    const double se = std::hypot(standard_error(rewards, 0, w), standard_error(rewards, n - w, n));
    // Printed, not judged (as --window says): the trial rewards carry the exploration and the plant's
    // noise, and the learnt mean wanders (docs/sim.md §4.4), so a first-against-last window is a coin
    // toss; the learning criterion is the mean's noise-free gain below (--min-gain).
    std::printf("trial reward: first %zu %.4f, last %zu %.4f (%+.1f %%, %.1f standard errors)\n", w, first, w, last,
                100.0 * (last - first) / first, (last - first) / se);
  }
  check_noise_free_gain(o, trial_rows);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"heave_e2e_probe - third party of the three-process tests (LCM)"};
  app.require_subcommand(1);
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  double timeout_s = 60.0;
  auto* bad = app.add_subcommand("bad-policies", "host a run and publish malformed policies");
  bad->add_option("--lcm-url", url)->capture_default_str();
  bad->add_option("--timeout", timeout_s, "per step [s]")->capture_default_str();
  WatchOptions wo;
  auto* w = app.add_subcommand("watch", "wait for a rig state + fault code to hold");
  w->add_option("--lcm-url", wo.url)->capture_default_str();
  w->add_option("--state", wo.state, "IDLE..ESTOP")->required();
  w->add_option("--fault", wo.fault, "fault code (docs/faults.md), 0 = none")->capture_default_str();
  w->add_option("--hold", wo.hold_s, "seconds the state must hold")->capture_default_str();
  w->add_option("--max-z", wo.max_z_m, "and |z| at most this [m] (held at centre)");
  w->add_option("--timeout", wo.timeout_s, "[s]")->capture_default_str();
  std::int64_t seq_offset = 1000000;
  auto* f = app.add_subcommand("forge", "publish one unsigned policy into the host's run");
  f->add_option("--lcm-url", url)->capture_default_str();
  f->add_option("--seq-offset", seq_offset, "above the seq of the host's last trial")->capture_default_str();
  f->add_option("--timeout", timeout_s, "[s]")->capture_default_str();
  CheckOptions co;
  auto* c = app.add_subcommand("check-run", "check a run directory's log and CSVs");
  c->add_option("run_dir", co.run_dir)->required()->check(CLI::ExistingDirectory);
  c->add_option("--min-flaps", co.min_flaps)->capture_default_str();
  c->add_option("--window", co.window, "trials per window of the printed trial-reward comparison")
      ->capture_default_str();
  c->add_option("--min-gain", co.min_gain_pct, "the final mean must beat the start by this [%], noise-free");
  c->add_option("--wing", co.wing, "the plant's wing for --min-gain")->capture_default_str();
  heave::e2e::CheckRawOptions ro;
  auto* raw = app.add_subcommand("check-raw", "check a run directory's raw samples (e2e_probe_raw.hpp)");
  raw->add_option("run_dir", ro.run_dir)->required()->check(CLI::ExistingDirectory);
  raw->add_option("--min-seconds", ro.min_seconds, "rig time the samples must span [s]")->required();
  raw->add_option("--rest-seconds", ro.rest_seconds, "rig time at rest after the last RUNNING tick [s]")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // the scripts wait for lines in redirected output
  try {
    if (*bad) return bad_policies(url, timeout_s);
    if (*w) return watch(wo);
    if (*f) return forge(url, seq_offset, timeout_s);
    if (*raw) {
      heave::e2e::check_raw(ro);
      return 0;
    }
    return check_run(co);
  } catch (const Failure& e) {
    std::fprintf(stderr, "heave_e2e_probe: FAILED: %s\n", e.what());
    return 1;
  } catch (const CLI::ValidationError& e) {
    std::fprintf(stderr, "heave_e2e_probe: %s\n", e.what());
    return 2;
  }
}
