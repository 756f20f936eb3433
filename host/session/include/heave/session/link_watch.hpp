// Watches the rig's reports for signs that another sender controls it (docs/hardening.md, "A rig
// without a key"): an unsigned rig accepts any well-formed HEAVE_POLICY, and one with a seq far
// above the host's makes every later policy of the real host stale. The session alone would then
// wait forever for trials of its own seqs; the watch turns that into a stop with a reason.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace heave::session {

class LinkWatch {
 public:
  // Every policy this process sends, before it is published.
  void sent_policy(std::int64_t run_id, std::int64_t seq);
  // A sentence naming what happened, the first time a report shows a policy of this host's run that
  // it never sent, or refuses one of its own as stale; empty otherwise (and after the first alarm).
  std::optional<std::string> on_status(const heave::status_t& s);
  std::optional<std::string> on_trial(const heave::trial_t& t);
  bool alarmed() const { return alarmed_; }

 private:
  std::optional<std::string> alarm(const std::string& what);
  bool watching(std::int64_t run_id) const { return max_seq_ >= 0 && run_id == run_id_; }

  std::int64_t run_id_ = 0;
  std::int64_t first_seq_ = -1;  // the range of seqs this process sent in its run
  std::int64_t max_seq_ = -1;
  bool alarmed_ = false;
};

}  // namespace heave::session
