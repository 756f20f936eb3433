// libFuzzer target: HEAVE_COMMAND from raw LCM payload bytes to the rig's decision. Invariants: a
// rejection always has a reason; an accepted command decodes to exactly the bytes received and is
// a known command; with a key it carries a valid tag and its seq is above every command accepted
// before (the replay guard covers ESTOP too); without a key an accepted non-ESTOP command's seq is
// above the last accepted one (ESTOP passes whatever its seq: safety first); an accepted ESTOP
// disables the drive on the next tick.
#include "link_world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace heave;
  using C = heave::command_t;
  fuzz::Bytes in(data, size);
  fuzz::LinkWorld w(in.u8());
  std::optional<std::int64_t> last_seq;          // any accepted command (keyed guard)
  std::optional<std::int64_t> last_ordered_seq;  // accepted non-ESTOP commands (the core's rule)
  std::uint64_t sent = 0;
  const auto before = w.rig.link->counters();
  while (in.left() > 0) {
    std::size_t n = 0;
    const std::uint8_t* p = in.take(in.u16() % 256, n);
    const std::vector<std::uint8_t> bytes = w.prepare<C>(p, n);
    const rig::io::LinkDecision d = w.rig.link->receive_command(bytes.data(), bytes.size());
    ++sent;
    fuzz::check_decision(d);
    if (!d.accepted) continue;
    C m;
    HEAVE_FUZZ_CHECK(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
    HEAVE_FUZZ_CHECK(m.command >= C::CENTER && m.command <= C::HEARTBEAT);
    if (w.keyed) {
      HEAVE_FUZZ_CHECK(!auth::check_tag(m, fuzz::fuzz_key()));
      if (last_seq) HEAVE_FUZZ_CHECK(m.seq > *last_seq);
    }
    if (m.command != C::ESTOP) {
      if (last_ordered_seq) HEAVE_FUZZ_CHECK(m.seq > *last_ordered_seq);
      last_ordered_seq = m.seq;
    }
    last_seq = m.seq;
    w.rig.tick();  // the command takes effect in the tick
    if (m.command == C::ESTOP)
      HEAVE_FUZZ_CHECK(w.rig.core.drive_disabled() && w.rig.core.state() == heave::status_t::ESTOP);
  }
  const auto c = w.rig.link->counters();
  HEAVE_FUZZ_CHECK(c.commands_received - before.commands_received == sent);
  HEAVE_FUZZ_CHECK(c.commands_rejected - before.commands_rejected <= sent);
  if (!w.keyed) HEAVE_FUZZ_CHECK(c.unauthenticated == 0 && c.replayed == 0);
  return 0;
}
