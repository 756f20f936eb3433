// ReplayGuard: the freshness half of the signed host link (docs/hardening.md). A command's seq must
// be above the last accepted command's; a policy's seq above the last accepted policy's of the same
// run_id; and once a CENTER/START has named the run, a policy must belong to it (the core's own
// run check, kept here too because the core forgets the run when heave-rig restarts).
// With a state file the guard survives a restart, so a message recorded before the restart cannot
// be replayed after it. The file is one line, rewritten (temporary file + rename: the old line or
// the new one) after every accepted message; LcmLink calls it on its own thread, never the tick.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "heave/common/error.hpp"

namespace heave::rig::io {

// A state file that exists but cannot be read or parsed: fail closed, naming the file and the fix.
class ReplayStateError : public heave::Error {
 public:
  using heave::Error::Error;
};

class ReplayGuard {
 public:
  ReplayGuard() = default;
  // Loads `state_file` ("" = in memory only). A missing file is a first start: empty guard.
  // Throws ReplayStateError when the file exists but is unreadable or malformed.
  explicit ReplayGuard(std::string state_file);

  // Empty when fresh; otherwise why not (the reason the link reports).
  Rejection check_policy(std::int64_t run_id, std::int64_t seq) const;
  Rejection check_command(std::int64_t seq) const;
  // Record an accepted message and, with a state file, persist it. False when the file could not
  // be written (the guard in memory is still updated; save_error() says why). `names_run`: the
  // command is a CENTER or START, which set the rig's run to its run_id.
  bool accept_policy(std::int64_t run_id, std::int64_t seq) noexcept;
  bool accept_command(std::int64_t seq, std::int64_t run_id, bool names_run) noexcept;

  const std::string& state_file() const noexcept { return file_; }
  const std::string& save_error() const noexcept { return save_error_; }
  bool has_policy() const noexcept { return has_policy_; }
  std::int64_t policy_run() const noexcept { return policy_run_; }
  std::int64_t policy_seq() const noexcept { return policy_seq_; }
  bool has_command() const noexcept { return has_command_; }
  std::int64_t command_seq() const noexcept { return command_seq_; }
  bool has_run() const noexcept { return has_run_; }
  std::int64_t run() const noexcept { return run_; }

 private:
  bool save() noexcept;

  std::string file_;
  std::string save_error_;
  bool has_policy_ = false, has_command_ = false, has_run_ = false;
  std::int64_t policy_run_ = -1, policy_seq_ = -1, command_seq_ = 0, run_ = -1;
};

}  // namespace heave::rig::io
