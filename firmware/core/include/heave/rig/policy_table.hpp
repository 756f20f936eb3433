// PolicyTable pair (thesis §3.4): the host loads the next policy into one table while the other
// executes. The tick swaps only at a period boundary and only to a complete policy that passed
// Waveform::validate against the rig's limits (validation happens before load(), off the tick).
// At a boundary with nothing pending the current policy repeats and the period is POLICY_LATE.
#pragma once

#include <array>
#include <cstdint>

#include "heave/common/waveform.hpp"

namespace heave::rig {

struct PolicyEntry {
  heave::Waveform waveform;  // validated
  std::int64_t run_id = -1;
  std::int64_t seq = -1;
};

struct BoundaryOutcome {
  bool changed = false;    // a new policy starts this period (POLICY_CHANGED)
  bool late = false;       // nothing pending: the current one repeats (POLICY_LATE)
  bool transient = false;  // the waveform actually differs from the last period's (TRANSIENT)
};

class PolicyTables {
 public:
  // Load a validated policy into the idle table (replacing an older pending one). noexcept: the
  // tick calls it with policies popped from the LCM queue.
  void load(const PolicyEntry& entry) noexcept;
  // At a period boundary: swap in the pending policy, if any.
  BoundaryOutcome at_boundary() noexcept;
  // Forget both tables (new run, fault).
  void clear() noexcept;
  // Drop a pending policy only (e.g. one of another run).
  void drop_pending() noexcept { pending_ = false; }

  bool has_active() const noexcept { return active_valid_; }
  bool has_pending() const noexcept { return pending_; }
  const PolicyEntry& active() const noexcept { return tables_[active_]; }
  const PolicyEntry& pending() const noexcept { return tables_[1 - active_]; }
  std::int64_t superseded() const noexcept { return superseded_; }  // pending ones replaced unrun

 private:
  std::array<PolicyEntry, 2> tables_{};
  int active_ = 0;
  bool active_valid_ = false;
  bool pending_ = false;
  std::int64_t superseded_ = 0;
};

// True when two waveforms are the same policy shape, period and amplitude (no wake transient).
bool same_motion(const heave::Waveform& a, const heave::Waveform& b) noexcept;

}  // namespace heave::rig
