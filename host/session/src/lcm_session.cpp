// heave learn's loop over LCM.
#include "heave/session/lcm_session.hpp"

#include <chrono>
#include <stdexcept>

#include "heave/common/clock.hpp"
#include "heave/common/error.hpp"
#include "heave/common/lcm_subscribe.hpp"

namespace heave::session {
namespace {

using heave::clock::mono_s;

class Handlers {
 public:
  Handlers(Session& s, long& malformed) : s_(s), malformed_(malformed) {}
  void on_trial(const lcm::ReceiveBuffer* rb, const std::string& /*channel*/) {
    heave::trial_t m;
    if (!decoded(m, rb)) return;
    s_.on_trial(m, mono_s());
  }
  void on_status(const lcm::ReceiveBuffer* rb, const std::string& /*channel*/) {
    heave::status_t m;
    if (!decoded(m, rb)) return;
    s_.on_status(m, mono_s());
  }

 private:
  // lcm-gen's decoders throw (std::length_error) on a negative array count: a crafted message must
  // count as malformed, not end the run.
  template <typename M>
  bool decoded(M& m, const lcm::ReceiveBuffer* rb) {
    try {
      if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0) return true;
    } catch (const std::exception&) {
    }
    ++malformed_;
    return false;
  }

  Session& s_;
  long& malformed_;
};

}  // namespace

LcmRunResult run_over_lcm(const std::string& url, const LinkConfig& link,
                          const std::function<std::unique_ptr<Session>(RigPort&)>& make_session,
                          const std::atomic<bool>& interrupted) {
  lcm::LCM lcm(url);
  if (!lcm.good())
    throw heave::Error("cannot open LCM at '" + url +
                       "' (expected e.g. udpm://239.255.76.67:7667?ttl=0; a udpm URL needs a multicast route)");
  std::optional<heave::auth::Key> key;
  if (!link.key_file.empty()) key = heave::auth::load_key_file(link.key_file);  // refuses a readable-by-others file
  LcmRigPort port(lcm, link, std::move(key));
  std::unique_ptr<Session> session = make_session(port);
  LcmRunResult result;
  Handlers h(*session, result.malformed_messages);
  heave::lcm_subscribe<&Handlers::on_trial>(lcm, link.trial_channel, &h);
  heave::lcm_subscribe<&Handlers::on_status>(lcm, link.status_channel, &h);
  session->start(mono_s());
  bool stop_noted = false;
  while (!session->finished()) {
    if (interrupted.load() && !stop_noted) {
      session->request_stop("interrupted (Ctrl-C)");
      stop_noted = true;
    }
    const int rc = lcm.handleTimeout(20);
    if (rc < 0) throw heave::Error("LCM at '" + url + "' failed while receiving");
    session->poll(mono_s());
  }
  result.ok = session->phase() == Session::Phase::Done;
  result.outcome = session->outcome();
  return result;
}

}  // namespace heave::session
