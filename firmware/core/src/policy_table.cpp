#include "heave/rig/policy_table.hpp"

namespace heave::rig {

void PolicyTables::load(const PolicyEntry& entry) noexcept {
  if (pending_) ++superseded_;
  tables_[1 - active_] = entry;
  pending_ = true;
}

BoundaryOutcome PolicyTables::at_boundary() noexcept {
  BoundaryOutcome out;
  if (!pending_) {
    out.late = active_valid_;
    return out;
  }
  const int next = 1 - active_;
  out.changed = true;
  out.transient = !active_valid_ || !same_motion(tables_[active_].waveform, tables_[next].waveform);
  active_ = next;
  active_valid_ = true;
  pending_ = false;
  return out;
}

void PolicyTables::clear() noexcept {
  active_valid_ = false;
  pending_ = false;
}

bool same_motion(const heave::Waveform& a, const heave::Waveform& b) noexcept {
  if (a.period_s() != b.period_s() || a.amplitude_m() != b.amplitude_m()) return false;
  const auto pa = a.normalized_params();
  const auto pb = b.normalized_params();
  for (std::size_t i = 0; i < pa.size(); ++i) {
    if (pa[i] != pb[i]) return false;
  }
  return true;
}

}  // namespace heave::rig
