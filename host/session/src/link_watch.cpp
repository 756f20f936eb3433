// The host's check that it alone drives its run (docs/hardening.md, "A rig without a key").
#include "heave/session/link_watch.hpp"

namespace heave::session {
namespace {

// The rig core's words for a policy whose seq is not above the last accepted one
// (firmware/core/src/rig_core_link.cpp) and the signed replay guard's (replay_guard.cpp).
constexpr const char* kStaleWords[] = {"stale or a duplicate", "replayed"};

bool says_stale(const std::string& rejection) {
  for (const char* w : kStaleWords)
    if (rejection.find(w) != std::string::npos) return true;
  return false;
}

}  // namespace

void LinkWatch::sent_policy(std::int64_t run_id, std::int64_t seq) {
  if (run_id != run_id_ || max_seq_ < 0) {
    run_id_ = run_id;
    first_seq_ = seq;
    max_seq_ = seq;
  }
  if (seq > max_seq_) max_seq_ = seq;
  if (seq < first_seq_) first_seq_ = seq;
}

std::optional<std::string> LinkWatch::alarm(const std::string& what) {
  if (alarmed_) return std::nullopt;
  alarmed_ = true;
  return what +
         ": another sender on the LCM network is driving the rig (a forged or foreign HEAVE_POLICY); the run "
         "stops. Signing prevents this: give the rig and this host the same key (heave keygen; rig "
         "link.key_file, heave learn --key-file), and the rig refuses every message not signed with it "
         "(docs/hardening.md)";
}

std::optional<std::string> LinkWatch::on_status(const heave::status_t& s) {
  if (!watching(s.run_id)) return std::nullopt;
  const std::string last = " (the last this host sent is " + std::to_string(max_seq_) + ")";
  // In RUNNING the core holds only policies of its current run (START drops another run's), so a
  // seq above ours there was sent by someone else.
  if (s.state == heave::status_t::RUNNING) {
    if (s.policy_seq > max_seq_)
      return alarm("the rig runs policy seq " + std::to_string(s.policy_seq) + " of run " + std::to_string(run_id_) +
                   ", which this host never sent" + last);
    if (s.pending_seq > max_seq_)
      return alarm("the rig holds pending policy seq " + std::to_string(s.pending_seq) + " of run " +
                   std::to_string(run_id_) + ", which this host never sent" + last);
  }
  if (s.rejected_seq >= first_seq_ && s.rejected_seq <= max_seq_ && says_stale(s.rejection))
    return alarm("the rig refuses this host's own policy seq " + std::to_string(s.rejected_seq) +
                 " as stale: a later seq of the run was accepted from elsewhere (" + s.rejection + ")");
  return std::nullopt;
}

std::optional<std::string> LinkWatch::on_trial(const heave::trial_t& t) {
  if (!watching(t.run_id) || t.policy_seq <= max_seq_) return std::nullopt;
  return alarm("the rig reports a trial of policy seq " + std::to_string(t.policy_seq) + " of run " +
               std::to_string(run_id_) + ", which this host never sent (the last it sent is " +
               std::to_string(max_seq_) + ")");
}

}  // namespace heave::session
