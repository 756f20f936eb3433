#include "heave/monitor/monitor.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "heave/session/config.hpp"
#include "heave/session/run_directory.hpp"

#include "assets.hpp"
#include "feeds.hpp"
#include "update_hub.hpp"

namespace heave::monitor {
namespace {

constexpr std::chrono::milliseconds kStreamWait{1000};  // a keep-alive comment at least this often
constexpr int kKeepAliveTimeout_s = 1;                  // how long stop() may wait for an idle client

// True for 127.0.0.0/8, ::1 and localhost; false for anything else, a name included.
bool is_loopback(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a{};
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

std::string sse_frame(const Update& u) { return "event: " + u.event + "\ndata: " + u.json + "\n\n"; }

}  // namespace

ListenAddress parse_listen(const std::string& text) {
  const auto colon = text.rfind(':');
  const std::string form = " (expected HOST:PORT, e.g. 127.0.0.1:8080; port 0 picks a free one)";
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw MonitorError("listen address '" + text + "' is not HOST:PORT" + form);
  ListenAddress a;
  a.host = text.substr(0, colon);
  if (a.host.size() > 2 && a.host.front() == '[' && a.host.back() == ']') a.host = a.host.substr(1, a.host.size() - 2);
  const std::string port = text.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) > 65535)
    throw MonitorError("listen address '" + text + "': port '" + port + "' is not a number in 0..65535" + form);
  a.port = std::stoi(port);
  a.loopback = is_loopback(a.host);
  return a;
}

namespace {
void take_config(const heave::session::LearnConfig& c, MonitorOptions& o) {
  o.settings.budget_flaps = c.stop.max_flaps;
  o.settings.priming = c.priming.enabled();
  o.channels.trial = c.link.trial_channel;
  o.channels.status = c.link.status_channel;
  o.channels.policy = c.link.policy_channel;
}
}  // namespace

MonitorOptions live_options(const std::string& lcm_url, const heave::session::LearnConfig& config) {
  MonitorOptions o;
  o.lcm_url = lcm_url;
  take_config(config, o);
  o.settings.source = "LCM " + lcm_url;
  return o;
}

void read_run_settings(const std::filesystem::path& run_dir, MonitorOptions& o) {
  namespace fs = std::filesystem;
  using heave::session::RunDirectory;
  const fs::path cfg = run_dir / RunDirectory::kConfigFile;
  if (!fs::exists(cfg))
    throw MonitorError(run_dir.string() + ": not a run directory (no " + RunDirectory::kConfigFile +
                       "; give the --out directory of heave learn or heave demo)");
  try {
    take_config(heave::session::load_config(cfg.string()), o);
  } catch (const heave::Error& e) {
    throw MonitorError(run_dir.string() + ": " + e.what());
  }
}

struct Monitor::Impl {
  MonitorOptions options;
  ListenAddress address;
  MonitorState state;
  detail::UpdateHub hub{state};
  std::unique_ptr<detail::Feed> feed;
  httplib::Server server;
  std::thread server_thread;
  int port = 0;
  std::atomic<std::int64_t> streams{0};
  bool stopped = false;

  explicit Impl(MonitorOptions o) : options(std::move(o)), state(options.settings) {}

  void routes() {
    for (std::size_t i = 0; i < detail::kNumAssets; ++i) {
      const detail::Asset& a = detail::kAssets[i];
      auto serve = [&a](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-cache");
        res.set_content(a.body.data(), a.body.size(), a.mime);
      };
      server.Get(a.path, serve);
      if (std::string_view(a.path) == "/index.html") server.Get("/", serve);
    }
    server.Get("/state", [this](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(hub.snapshot().json, "application/json");
    });
    server.Get("/events", [this](const httplib::Request&, httplib::Response& res) { stream(res); });
  }

  // One Server-Sent Events stream: the snapshot, then every update; a comment when idle, so a
  // closed tab is noticed within kStreamWait and its thread returns to the pool.
  void stream(httplib::Response& res) {
    ++streams;
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    auto cursor = std::make_shared<std::uint64_t>(0);
    auto started = std::make_shared<bool>(false);
    res.set_chunked_content_provider(
        "text/event-stream", [this, cursor, started](std::size_t, httplib::DataSink& sink) {
          detail::UpdateHub::Batch b = *started ? hub.next(*cursor, kStreamWait) : hub.start();
          *started = true;
          if (b.closed) {
            sink.done();
            return false;
          }
          std::string out = b.updates.empty() ? std::string(": idle\n\n") : std::string();
          for (const Update& u : b.updates) out += sse_frame(u);
          *cursor = b.cursor;
          return sink.write(out.data(), out.size());
        });
  }

  void bind() {
    server.set_keep_alive_timeout(kKeepAliveTimeout_s);
    // httplib's default adds SO_REUSEPORT, with which a second monitor on the port would bind too and
    // take half the browsers: reuse only the address (a restart right after a stop still binds).
    server.set_socket_options([](socket_t sock) {
      const int yes = 1;
      ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    if (address.port == 0) {
      port = server.bind_to_any_port(address.host);
      if (port < 0) port = 0;
    } else {
      port = server.bind_to_port(address.host, address.port) ? address.port : 0;
    }
    if (port == 0)
      throw MonitorError("cannot listen on " + options.listen +
                         " (in use, or not an address of this machine; try another port or 127.0.0.1:0)");
  }
};

Monitor::Monitor(MonitorOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  Impl& m = *impl_;
  const bool live = !m.options.lcm_url.empty();
  if (live == !m.options.run_dir.empty())
    throw MonitorError("give an LCM URL to watch a run live, or a run directory to replay one (one of the two)");
  m.address = parse_listen(m.options.listen);
  if (!m.address.loopback && !m.options.allow_remote)
    throw MonitorError("listen address '" + m.options.listen +
                       "' is not loopback: the page has no authentication, so anyone who reaches it sees the run; "
                       "pass --allow-remote to bind it anyway, or listen on 127.0.0.1");
  m.routes();
  m.bind();
  if (!m.address.loopback)
    std::fprintf(stderr,
                 "heave monitor: WARNING: listening on %s, not loopback: the page has no authentication, anyone who "
                 "can reach this address sees the run\n",
                 m.options.listen.c_str());
  if (live)
    m.feed = std::make_unique<detail::LcmFeed>(m.hub, m.options.lcm_url, m.options.channels);
  else
    m.feed = std::make_unique<detail::LogFeed>(m.hub, m.options.run_dir / heave::session::RunDirectory::kLogFile,
                                               m.options.channels);
  m.server_thread = std::thread([&m] { m.server.listen_after_bind(); });
  // httplib's stop() does nothing before listen_after_bind() has begun: wait for it (the socket is
  // bound and listening already, so no client is refused meanwhile).
  while (!m.server.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

Monitor::~Monitor() { stop(); }

void Monitor::stop() {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  m.hub.close();
  m.server.stop();
  if (m.server_thread.joinable()) m.server_thread.join();
  if (m.feed) m.feed->stop();
}

std::string Monitor::url() const {
  const std::string& h = impl_->address.host;
  const bool v6 = h.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + h + "]" : h) + ":" + std::to_string(impl_->port) + "/";
}

int Monitor::port() const { return impl_->port; }
MonitorCounts Monitor::counts() const { return impl_->hub.counts(); }
std::int64_t Monitor::clients_served() const { return impl_->streams.load(); }

}  // namespace heave::monitor
