// The session's LCM side (lcm_session.hpp). LcmRigPort over LCM's in-process memq:// provider: what
// goes out on the configured policy/command channels, decoded, and its HMAC tag with a key
// (docs/hardening.md). run_over_lcm: memq:// only delivers to the instance that published, and
// run_over_lcm owns its instance, so the rig's side is played from an LCM log through the file://
// provider (no network): statuses, trials and raw batches reach the session, and a malformed one is
// counted.
#include "heave/session/lcm_session.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/lcm_subscribe.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/session/run_directory.hpp"

namespace heave::session {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("heave_lcm_session_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

heave::auth::Key key(char c) { return heave::auth::parse_key_hex(std::string(64, c)); }

struct Sink {
  std::vector<heave::policy_t> policies;
  std::vector<heave::command_t> commands;
  void on_policy(const lcm::ReceiveBuffer*, const std::string&, const heave::policy_t* m) { policies.push_back(*m); }
  void on_command(const lcm::ReceiveBuffer*, const std::string&, const heave::command_t* m) { commands.push_back(*m); }
};

heave::policy_t a_policy() {
  heave::policy_t p{};
  p.utime = 1700000000000001, p.run_id = 41, p.seq = 9;
  p.period_s = 1.0, p.amplitude_m = 0.05;
  p.num_params = 5, p.params = {0.1, 0.5, 1.0, 0.5, 0.1};
  return p;
}

heave::command_t a_command() {
  heave::command_t c{};
  c.utime = 1700000000000002, c.run_id = 41, c.seq = 123456, c.command = heave::command_t::START;
  return c;
}

// Sends one policy and one command through a port on `link`'s channels and returns what arrived.
Sink round_trip(const LinkConfig& link, std::optional<heave::auth::Key> k) {
  lcm::LCM lcm("memq://");
  EXPECT_TRUE(lcm.good());
  Sink sink;
  heave::lcm_subscribe<&Sink::on_policy>(lcm, link.policy_channel, &sink);
  heave::lcm_subscribe<&Sink::on_command>(lcm, link.command_channel, &sink);
  LcmRigPort port(lcm, link, std::move(k));
  port.send_policy(a_policy());
  port.send_command(a_command());
  while (lcm.handleTimeout(0) > 0) {
  }
  return sink;
}

template <class Msg>
std::vector<std::uint8_t> encoded(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

TEST(LcmRigPort, PublishesEveryFieldOnTheConfiguredChannelsUnsignedWithoutAKey) {
  LinkConfig link;
  link.policy_channel = "TEST_POLICY";
  link.command_channel = "TEST_COMMAND";
  const Sink s = round_trip(link, std::nullopt);
  ASSERT_EQ(s.policies.size(), 1u);
  ASSERT_EQ(s.commands.size(), 1u);
  // The same bytes as what the session handed over: every field, and no tag.
  EXPECT_EQ(encoded(s.policies[0]), encoded(a_policy()));
  EXPECT_EQ(encoded(s.commands[0]), encoded(a_command()));
  EXPECT_EQ(s.policies[0].tag_length, 0);
}

// What the rig's verifier computes (auth.hpp): the HMAC over the message with its tag emptied.
template <class Msg>
bool verifies(const Msg& m, const heave::auth::Key& k) {
  const auto b = heave::auth::signed_bytes(m);
  return heave::auth::verify_hmac(k, b.data(), b.size(), m.tag.data(), m.tag.size());
}

TEST(LcmRigPort, WithAKeyEveryMessageCarriesTheHmacOfItsUnsignedEncoding) {
  const Sink s = round_trip(LinkConfig{}, key('c'));
  ASSERT_EQ(s.policies.size(), 1u);
  ASSERT_EQ(s.commands.size(), 1u);
  const heave::policy_t& p = s.policies[0];
  ASSERT_EQ(p.tag_length, static_cast<std::int32_t>(heave::auth::kTagBytes));
  EXPECT_EQ(heave::auth::signed_bytes(p), encoded(a_policy())) << "signing must not change the payload";
  const auto bytes = encoded(a_policy());
  const heave::auth::Tag t = heave::auth::hmac_sha256(key('c'), bytes.data(), bytes.size());
  EXPECT_EQ(p.tag, std::vector<std::uint8_t>(t.begin(), t.end()));
  EXPECT_TRUE(verifies(p, key('c')));
  EXPECT_FALSE(verifies(p, key('d'))) << "another key's verifier must refuse it";
  EXPECT_TRUE(verifies(s.commands[0], key('c')));
  heave::command_t altered = s.commands[0];
  altered.command = heave::command_t::ESTOP;
  EXPECT_FALSE(verifies(altered, key('c')));
}

// Without priming: the scripted rig log below runs candidates from seq 1 (priming's own tests are
// session_priming_test.cpp; over LCM it is the same Session).
LearnConfig lcm_config(int max_flaps) {
  LearnConfig c;
  c.run_id = 77;
  c.stop.max_flaps = max_flaps;
  c.priming.max_flaps = 0;
  return c;
}

// Records what the session sends (run_over_lcm's port is given to make_session).
struct Forward final : RigPort {
  RigPort* to = nullptr;
  std::vector<std::int8_t> commands;
  std::vector<std::int64_t> policy_seqs;
  void send_policy(const heave::policy_t& m) override {
    policy_seqs.push_back(m.seq);
    to->send_policy(m);
  }
  void send_command(const heave::command_t& m) override {
    if (m.command != heave::command_t::HEARTBEAT) commands.push_back(m.command);
    to->send_command(m);
  }
};

// run_over_lcm's make_session: a session that sends through `fwd`, which forwards to the port.
std::function<std::unique_ptr<Session>(RigPort&)> via(Forward& fwd, const LearnConfig& c,
                                                      SessionObserver* o = nullptr) {
  return [&fwd, c, o](RigPort& port) {
    fwd.to = &port;
    return std::make_unique<Session>(c, nullptr, fwd, o);
  };
}

struct Watch final : SessionObserver {
  std::vector<Progress> progress;
  void on_progress(const Progress& p) override { progress.push_back(p); }
};

void log_raw(lcm::LogFile& log, const std::string& channel, std::vector<std::uint8_t> b, std::int64_t t_us) {
  lcm::LogEvent e;
  e.eventnum = 0, e.timestamp = t_us, e.channel = channel;
  e.datalen = static_cast<std::int32_t>(b.size()), e.data = b.data();
  ASSERT_EQ(log.writeEvent(&e), 0);
}

template <class Msg>
void log_event(lcm::LogFile& log, const std::string& channel, const Msg& m, std::int64_t t_us) {
  log_raw(log, channel, encoded(m), t_us);
}

heave::status_t status(std::int8_t state, std::int64_t policy_seq, std::int64_t pending_seq) {
  heave::status_t s{};
  s.run_id = 77, s.state = state, s.rejected_seq = -1;
  s.policy_seq = policy_seq, s.pending_seq = pending_seq;
  return s;
}

// HEAVE_RAW during centering as heave-rig sends it: 40 samples in raw_batch_t of 16, 16 and 8; then
// a lone raw_sample_t, what a rig from before batching sent.
void write_raw(lcm::LogFile& log, const std::string& channel, std::int64_t& t) {
  heave::raw_batch_t b{};
  for (int k = 0; k < 40; ++k) {
    heave::raw_sample_t r{};
    r.tick = k, r.state = heave::status_t::CENTERING, r.phase_s = -1.0;
    b.samples.push_back(r);
    if (b.samples.size() == 16 || k == 39) {
      b.n = static_cast<std::int16_t>(b.samples.size());
      log_event(log, channel, b, t += 10);
      b.samples.clear();
    }
  }
  log_event(log, channel, heave::raw_sample_t{}, t += 10);
}

// The rig's half of a 4-flap run, as the session's bring-up expects it (session.hpp), plus one
// undecodable HEAVE_TRIAL and one message on a channel nobody listens to; with_raw: write_raw's.
void write_rig_log(const fs::path& path, const std::vector<double>& rewards, bool with_raw = false) {
  lcm::LogFile log(path.string(), "w");
  ASSERT_TRUE(log.good());
  using S = heave::status_t;
  std::int64_t t = 1000;
  const LinkConfig ch;
  log_event(log, ch.status_channel, status(S::IDLE, -1, -1), t += 10);
  if (with_raw) write_raw(log, ch.raw_channel, t);
  log_event(log, ch.status_channel, status(S::READY, -1, -1), t += 10);  // centred: seq 1 goes out
  log_event(log, ch.status_channel, status(S::READY, -1, 1), t += 10);   // loaded: START
  log_event(log, ch.status_channel, status(S::RUNNING, 1, -1), t += 10);
  log_raw(log, ch.trial_channel, {1, 2, 3, 4, 5}, t += 10);
  log_raw(log, "SOMEONE_ELSE", {1, 2, 3, 4, 5}, t += 10);
  for (std::size_t i = 0; i < rewards.size(); ++i) {
    heave::trial_t tr{};
    tr.run_id = 77, tr.trial_index = static_cast<std::int64_t>(i), tr.policy_seq = tr.trial_index + 1;
    tr.period_s = 1.0, tr.reward = rewards[i], tr.num_samples = 1000;
    tr.flags = std::int32_t{heave::trial_t::POLICY_CHANGED} | std::int32_t{heave::trial_t::TRANSIENT};
    log_event(log, ch.trial_channel, tr, t += 10);
  }
  log_event(log, ch.status_channel, status(S::READY, 4, -1), t += 10);  // the stop taken
}

TEST(RunOverLcm, StatusesAndTrialsReachTheSessionAndAMalformedOneIsCounted) {
  const fs::path d = fresh_dir("replay");
  const std::vector<double> rewards = {1.25, 1.5, 1.75, 2.0};  // the 4th runs while the rig stops
  write_rig_log(d / "rig.lcmlog", rewards);
  Watch watch;
  Forward fwd;
  const std::atomic<bool> interrupted{false};
  const LcmRunResult r = run_over_lcm("file://" + (d / "rig.lcmlog").string() + "?speed=0", LinkConfig{},
                                      via(fwd, lcm_config(4), &watch), interrupted);
  EXPECT_TRUE(r.ok) << r.outcome;
  EXPECT_NE(r.outcome.find("flap budget of 4"), std::string::npos) << r.outcome;
  EXPECT_EQ(r.malformed_messages, 1);
  ASSERT_EQ(watch.progress.size(), rewards.size());
  for (std::size_t i = 0; i < rewards.size(); ++i) {
    EXPECT_EQ(watch.progress[i].flaps, static_cast<std::int64_t>(i) + 1);
    EXPECT_EQ(watch.progress[i].last_reward, rewards[i]);
    EXPECT_EQ(watch.progress[i].last_use, FlapUse::Counted);
  }
  using C = heave::command_t;
  EXPECT_EQ(fwd.commands, (std::vector<std::int8_t>{C::CENTER, C::START, C::STOP}));
  EXPECT_EQ(fwd.policy_seqs, (std::vector<std::int64_t>{1, 2, 3, 4})) << "one period ahead, none past the budget";
  fs::remove_all(d);
}

// HEAVE_RAW as heave-rig sends it (raw_batch_t, 16 samples at most) reaches the run directory's
// log; a lone raw_sample_t on the channel (a rig from before batching) is malformed, not logged.
TEST(RunOverLcm, RawBatchesReachTheRunDirectoryAndALoneSampleIsMalformed) {
  const fs::path d = fresh_dir("raw");
  write_rig_log(d / "rig.lcmlog", {1.25, 1.5, 1.75, 2.0}, /*with_raw=*/true);
  const LearnConfig c = lcm_config(4);
  auto dir = RunDirectory::create(d / "run", c);
  dir->set_durable(false);
  Forward fwd;
  const auto make = [&](RigPort& port) {
    fwd.to = &port;
    return std::make_unique<Session>(c, dir.get(), fwd);
  };
  const std::atomic<bool> interrupted{false};
  const LcmRunResult r = run_over_lcm("file://" + (d / "rig.lcmlog").string() + "?speed=0", c.link, make, interrupted);
  EXPECT_TRUE(r.ok) << r.outcome;
  EXPECT_EQ(r.malformed_messages, 2) << "the undecodable trial and the lone raw_sample_t";
  dir.reset();
  long malformed = 0;
  const auto raw = RunDirectory::read_raw(d / "run" / RunDirectory::kLogFile, c.link.raw_channel, &malformed);
  EXPECT_EQ(malformed, 0);
  ASSERT_EQ(raw.size(), 40u);
  for (std::size_t i = 0; i < raw.size(); ++i) EXPECT_EQ(raw[i].tick, static_cast<std::int64_t>(i));
  fs::remove_all(d);
}

TEST(RunOverLcm, AnInterruptStopsCleanlyAndSilenceFailsWithTheReason) {
  Forward fwd;
  const std::atomic<bool> stop{true}, go_on{false};
  LcmRunResult r = run_over_lcm("memq://", LinkConfig{}, via(fwd, lcm_config(10)), stop);
  EXPECT_TRUE(r.ok) << r.outcome;
  EXPECT_NE(r.outcome.find("interrupted"), std::string::npos) << r.outcome;
  LearnConfig quiet = lcm_config(10);
  quiet.link.rig_timeout_s = 0.2;  // no rig on memq://: nothing ever answers
  r = run_over_lcm("memq://", quiet.link, via(fwd, quiet), go_on);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.outcome.find("no HEAVE_STATUS"), std::string::npos) << r.outcome;
}

// The rig's half of a run that another sender takes over (docs/hardening.md, "A rig without a key"):
// after seq 1 runs, a forged seq 1000001 is pending and runs; the rig stops when told.
void write_takeover_log(const fs::path& path) {
  lcm::LogFile log(path.string(), "w");
  ASSERT_TRUE(log.good());
  using S = heave::status_t;
  std::int64_t t = 1000;
  const LinkConfig ch;
  log_event(log, ch.status_channel, status(S::READY, -1, -1), t += 10);  // centred: seq 1 goes out
  log_event(log, ch.status_channel, status(S::READY, -1, 1), t += 10);   // loaded: START
  log_event(log, ch.status_channel, status(S::RUNNING, 1, -1), t += 10);
  log_event(log, ch.status_channel, status(S::RUNNING, 1, 1000001), t += 10);  // the forged policy
  for (std::int64_t seq : {1000001, 1000001, 1000001}) {
    heave::trial_t tr{};
    tr.run_id = 77, tr.policy_seq = seq, tr.period_s = 1.0, tr.reward = 1.0, tr.num_samples = 1000;
    log_event(log, ch.trial_channel, tr, t += 10);
  }
  log_event(log, ch.status_channel, status(S::READY, 1000001, -1), t += 10);  // the STOP taken
}

TEST(RunOverLcm, APolicyThisHostNeverSentStopsTheRunAndSaysSigningPreventsIt) {
  const fs::path d = fresh_dir("takeover");
  write_takeover_log(d / "rig.lcmlog");
  Forward fwd;
  const std::atomic<bool> interrupted{false};
  const LcmRunResult r = run_over_lcm("file://" + (d / "rig.lcmlog").string() + "?speed=0", LinkConfig{},
                                      via(fwd, lcm_config(100)), interrupted);
  EXPECT_FALSE(r.ok) << "a run another sender drove is a failure, not a finished run";
  EXPECT_NE(r.outcome.find("policy seq 1000001 of run 77, which this host never sent"), std::string::npos) << r.outcome;
  EXPECT_NE(r.outcome.find("Signing prevents this"), std::string::npos) << r.outcome;
  using C = heave::command_t;
  ASSERT_FALSE(fwd.commands.empty());
  EXPECT_EQ(fwd.commands.back(), std::int8_t{C::STOP}) << "the rig is stopped, not left to the forger";
  EXPECT_EQ(fwd.policy_seqs.size(), 2u) << "seq 1 and the one streamed ahead; nothing after the alarm";
  fs::remove_all(d);
}

extern "C" void on_test_alarm(int /*sig*/) {}

// A signal landing in LCM's wait (select() fails with EINTR) is the interrupt arriving, not a
// failure of the link: the run still ends with the interrupt's clean stop.
TEST(RunOverLcm, ASignalInsideLcmsWaitIsNotALinkFailure) {
  struct sigaction sa {};
  sa.sa_handler = on_test_alarm;  // no SA_RESTART: select() returns EINTR
  struct sigaction old {};
  ASSERT_EQ(::sigaction(SIGALRM, &sa, &old), 0);
  Forward fwd;
  std::atomic<bool> interrupted{false};
  LearnConfig c = lcm_config(10);
  c.link.rig_timeout_s = 30.0;
  const auto make = [&](RigPort& port) {
    fwd.to = &port;
    return std::make_unique<Session>(c, nullptr, fwd, nullptr);
  };
  // The flag is set just before the signal, as heave learn's handler does; several signals in a row.
  itimerval every_50ms{{0, 50000}, {0, 50000}};
  ASSERT_EQ(::setitimer(ITIMER_REAL, &every_50ms, nullptr), 0);
  std::thread raise_later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(175));
    interrupted.store(true);
  });
  LcmRunResult r;
  EXPECT_NO_THROW(r = run_over_lcm("memq://", c.link, make, interrupted));
  raise_later.join();
  itimerval off{};
  ::setitimer(ITIMER_REAL, &off, nullptr);
  ::sigaction(SIGALRM, &old, nullptr);
  EXPECT_TRUE(r.ok) << r.outcome;
  EXPECT_TRUE(r.interrupted);
  EXPECT_NE(r.outcome.find("interrupted"), std::string::npos) << r.outcome;
}

TEST(RunOverLcm, ABadUrlOrKeyFileIsAClearErrorBeforeTheSessionExists) {
  bool made = false;
  const auto make = [&](RigPort&) -> std::unique_ptr<Session> {
    made = true;
    return nullptr;
  };
  const std::atomic<bool> no{false};
  for (const std::string url : {"nosuchprovider://x", "file:///nonexistent/heave/rig.lcmlog?speed=0"}) {
    try {
      run_over_lcm(url, LinkConfig{}, make, no);
      ADD_FAILURE() << url << " accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("'" + url + "'"), std::string::npos) << e.what();
    }
  }
  const fs::path d = fresh_dir("key");
  LinkConfig link;
  link.key_file = (d / "absent.key").string();
  EXPECT_THROW(run_over_lcm("memq://", link, make, no), heave::auth::AuthError);
  link.key_file = (d / "host.key").string();
  std::ofstream(link.key_file) << std::string(64, 'a') << '\n';
  ::chmod(link.key_file.c_str(), 0644);  // readable by others: refused
  EXPECT_THROW(run_over_lcm("memq://", link, make, no), heave::auth::AuthError);
  EXPECT_FALSE(made);
  ::chmod(link.key_file.c_str(), 0600);  // the same file, private: taken, and the session is made
  Forward fwd;
  const std::atomic<bool> stop{true};
  EXPECT_TRUE(run_over_lcm("memq://", link, via(fwd, lcm_config(10)), stop).ok);
  fs::remove_all(d);
}

}  // namespace
}  // namespace heave::session
