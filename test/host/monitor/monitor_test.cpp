// Monitor: the page, /state and /events over real HTTP on loopback, fed by a run directory's log
// (docs/monitor.md §3); the address rules.
#include "heave/monitor/monitor.hpp"

#include <httplib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "heave/raw_batch_t.hpp"
#include "heave/session/run_directory.hpp"

namespace heave::monitor {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("heave_monitor_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

void log_flaps(heave::session::RunDirectory& rd, int from, int to) {
  for (int i = from; i < to; ++i) {
    heave::policy_t p{};
    p.run_id = 5;
    p.seq = i + 1;
    p.period_s = 1.0;
    p.amplitude_m = 0.05;
    p.num_params = 5;
    p.params = {0.5 + (i >= 2 ? 0.001 * i : 0.0), 0.87, 1, 0.87, 0.5};  // flaps 0, 1 prime
    rd.log_policy(p);
    heave::trial_t t{};
    t.run_id = 5;
    t.trial_index = i;
    t.policy_seq = i + 1;
    t.period_s = 1.0;
    t.reward = 2.0 + 0.01 * i;
    rd.log_trial(t);
  }
}

// GETs /state until `pred` holds for it (the log feed reads in its own thread), up to 5 s.
json wait_state(httplib::Client& c, const std::function<bool(const json&)>& pred) {
  json j;
  for (int i = 0; i < 100; ++i) {
    if (auto r = c.Get("/state"); r && r->status == 200) {
      j = json::parse(r->body);
      if (pred(j)) return j;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return j;
}

TEST(Monitor, ReplaysARunDirectoryAndFollowsItWhileItGrows) {
  const fs::path d = fresh_dir("replay");
  heave::session::LearnConfig cfg;
  cfg.stop.max_flaps = 40;
  auto rd = heave::session::RunDirectory::create(d, cfg);
  log_flaps(*rd, 0, 10);
  MonitorOptions o;
  o.run_dir = d;
  o.listen = "127.0.0.1:0";
  read_run_settings(d, o);
  Monitor m(o);
  ASSERT_GT(m.port(), 0);
  EXPECT_EQ(m.url(), "http://127.0.0.1:" + std::to_string(m.port()) + "/");
  httplib::Client c("127.0.0.1", m.port());
  json s = wait_state(c, [](const json& j) { return j["counts"]["flaps"] == 10; });
  EXPECT_EQ(s["counts"]["flaps"], 10);
  EXPECT_EQ(s["counts"]["priming_flaps"], 2);
  EXPECT_EQ(s["counts"]["remaining"], 40 - 8);
  log_flaps(*rd, 10, 15);  // the run goes on
  s = wait_state(c, [](const json& j) { return j["counts"]["flaps"] == 15; });
  EXPECT_EQ(s["counts"]["flaps"], 15);
  EXPECT_DOUBLE_EQ(s["flaps"]["reward"].back().get<double>(), 2.14);

  const auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("Heave monitor"), std::string::npos);
  const auto js = c.Get("/monitor.js");
  ASSERT_TRUE(js);
  EXPECT_NE(js->body.find("EventSource"), std::string::npos);
  EXPECT_EQ(js->get_header_value("Content-Type").rfind("text/javascript", 0), 0u);
  EXPECT_EQ(c.Get("/nothing")->status, 404);

  // An event stream begins with the whole state.
  std::string stream;
  httplib::Client sc("127.0.0.1", m.port());
  (void)sc.Get("/events", [&](const char* data, std::size_t n) {
    stream.append(data, n);
    return stream.find("\n\n") == std::string::npos;
  });
  EXPECT_EQ(stream.rfind("event: snapshot\ndata: {", 0), 0u) << stream.substr(0, 80);
  EXPECT_EQ(m.clients_served(), 1);
  m.stop();
  rd.reset();
  fs::remove_all(d);
}

// A run's HEAVE_RAW events (raw_batch_t, as heave learn logs them) replay into the measured period.
TEST(Monitor, ReplaysTheMeasuredPeriodFromTheLoggedRawBatches) {
  const fs::path d = fresh_dir("replay_raw");
  heave::session::LearnConfig cfg;
  auto rd = heave::session::RunDirectory::create(d, cfg);
  log_flaps(*rd, 0, 4);  // policy seq 2 is known: its period closes the measured one
  heave::raw_batch_t b{};
  for (int k = 0; k <= 1000; ++k) {
    heave::raw_sample_t r{};
    r.tick = k;
    r.phase_s = k == 1000 ? 0.0 : 0.001 * k;  // the last one is the next period's boundary
    r.z_m = 0.05 * std::sin(2 * M_PI * r.phase_s);
    r.z_ref_m = r.z_m;
    r.policy_seq = k == 1000 ? 3 : 2;
    b.samples.push_back(r);
    if (b.samples.size() == 16 || k == 1000) {
      b.n = static_cast<std::int16_t>(b.samples.size());
      rd->log_raw(b);
      b.samples.clear();
    }
  }
  rd.reset();  // flushed: the raw events are buffered until a trial
  MonitorOptions o;
  o.run_dir = d;
  o.listen = "127.0.0.1:0";
  read_run_settings(d, o);
  Monitor m(o);
  httplib::Client c("127.0.0.1", m.port());
  const json s = wait_state(c, [](const json& j) { return j["period"].is_object() && j["period"]["seq"] == 2; });
  ASSERT_TRUE(s["period"].is_object()) << s.dump().substr(0, 200);
  EXPECT_EQ(s["period"]["seq"], 2);
  EXPECT_NEAR(s["period"]["phase_s"].back().get<double>(), 1.0, 1e-6);
  double peak = 0;
  for (const auto& z : s["period"]["z_m"]) peak = std::max(peak, std::abs(z.get<double>()));
  EXPECT_NEAR(peak, 0.05, 0.05 * 0.01);
  m.stop();
  fs::remove_all(d);
}

TEST(Monitor, TheAddressIsCheckedAndLoopbackUnlessAllowed) {
  EXPECT_TRUE(parse_listen("127.0.0.1:8080").loopback);
  EXPECT_TRUE(parse_listen("localhost:0").loopback);
  EXPECT_TRUE(parse_listen("[::1]:80").loopback);
  EXPECT_FALSE(parse_listen("0.0.0.0:8080").loopback);
  EXPECT_FALSE(parse_listen("192.168.1.4:8080").loopback);
  for (const char* bad : {"8080", "127.0.0.1:", ":80", "127.0.0.1:99999", "127.0.0.1:http"}) {
    try {
      (void)parse_listen(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const MonitorError& e) {
      EXPECT_NE(std::string(e.what()).find("HOST:PORT"), std::string::npos) << e.what();
    }
  }
  const fs::path d = fresh_dir("remote");
  { auto rd = heave::session::RunDirectory::create(d, {}); }
  MonitorOptions o;
  o.run_dir = d;
  o.listen = "0.0.0.0:0";
  try {
    Monitor m(o);
    ADD_FAILURE() << "bound 0.0.0.0 without allow_remote";
  } catch (const MonitorError& e) {
    EXPECT_NE(std::string(e.what()).find("--allow-remote"), std::string::npos) << e.what();
  }
  o.listen = "127.0.0.1:0";
  Monitor first(o);
  o.listen = "127.0.0.1:" + std::to_string(first.port());
  try {
    Monitor second(o);
    ADD_FAILURE() << "two monitors on one port";
  } catch (const MonitorError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

TEST(Monitor, ANonRunDirectoryOrBothSourcesAreRefused) {
  MonitorOptions o;
  EXPECT_THROW(read_run_settings("/nonexistent/run", o), MonitorError);
  o.listen = "127.0.0.1:0";
  EXPECT_THROW(Monitor{o}, MonitorError);  // neither source
  o.lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  o.run_dir = "/tmp";
  EXPECT_THROW(Monitor{o}, MonitorError);  // both
}

}  // namespace
}  // namespace heave::monitor
