// Builders for the host -> rig messages (docs/design.md §3.3), so every sender fills HEAVE_POLICY
// and HEAVE_COMMAND the same way. Header-only: heave_common does not link the LCM types (the plant
// and heave-sim need none); whoever includes this links heave_lcmtypes. They build unsigned messages (tag_length = 0):
// the signer (heave/auth/auth.hpp) adds the tag afterwards, over exactly these fields.
#pragma once

#include <cstdint>
#include <span>

#include "heave/command_t.hpp"
#include "heave/common/waveform.hpp"
#include "heave/policy_t.hpp"

namespace heave {

// A policy of the given shape parameters (knots 1..5 before scaling), period [s] and peak |z| [m];
// utime_us is the sender's clock [us since the Unix epoch], 0 where none is meaningful.
inline heave::policy_t make_policy(std::int64_t run_id, std::int64_t seq, std::span<const double> params,
                                   double period_s, double amplitude_m, std::int64_t utime_us = 0) {
  heave::policy_t m{};
  m.utime = utime_us;
  m.run_id = run_id;
  m.seq = seq;
  m.period_s = period_s;
  m.amplitude_m = amplitude_m;
  m.num_params = static_cast<std::int32_t>(params.size());
  m.params.assign(params.begin(), params.end());
  m.tag_length = 0;
  return m;
}

inline heave::policy_t make_policy(std::int64_t run_id, std::int64_t seq, const Waveform& waveform,
                                   std::int64_t utime_us = 0) {
  return make_policy(run_id, seq, waveform.params(), waveform.period_s(), waveform.amplitude_m(), utime_us);
}

// A command (one of command_t's constants).
inline heave::command_t make_command(std::int64_t run_id, std::int64_t seq, std::int8_t command,
                                     std::int64_t utime_us = 0) {
  heave::command_t m{};
  m.utime = utime_us;
  m.run_id = run_id;
  m.seq = seq;
  m.command = command;
  m.tag_length = 0;
  return m;
}

}  // namespace heave
