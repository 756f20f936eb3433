// libFuzzer target: the CANopen decoders of canopen/ on arbitrary input; the first byte picks one.
//   0  CiA 402 statusword: a decoded state re-encodes to a statusword that decodes to it again and
//      agrees with the input on the state bits (0..3, 5, 6); the name is never empty.
//   1  CiA 402 state machines: arbitrary controlwords, faults and statuswords. The device makes only
//      the profile's transitions; its power stage is on only in Operation enabled, Quick stop active
//      and Fault reaction active. The enabler only ever sends the profile's commands, never more
//      fault resets than allowed, and only disable voltage once it gave up.
//   2  EMCY / heartbeat / NMT / SYNC frames: accepted only with the exact id range and DLC, and
//      re-encoded to the very same bytes; names never empty; register names fit their buffer.
//   3  a candump -l line: parsed, formatted back and parsed again gives the same frame and time.
#include <cstring>
#include <string>
#include <string_view>

#include "heave/canopen/candump.hpp"
#include "heave/canopen/cia402.hpp"
#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/emcy.hpp"
#include "heave/canopen/nmt.hpp"

#include "fuzz_common.hpp"

namespace {

using namespace heave::canopen;
using heave::fuzz::Bytes;
namespace c402 = heave::canopen::cia402;

void statusword(Bytes& in) {
  const std::uint16_t sw = in.u16();
  const c402::State s = c402::decode(sw);
  HEAVE_FUZZ_CHECK(!c402::name(s).empty());
  if (s == c402::State::Unknown) return;
  const std::uint16_t again = c402::encode(s);
  HEAVE_FUZZ_CHECK(c402::decode(again) == s);
  // Bit 5 (quick stop) tells apart only the states that are not decoded on bits 0..3, 6 alone.
  const bool by_0x4f = s == c402::State::NotReadyToSwitchOn || s == c402::State::SwitchOnDisabled ||
                       s == c402::State::FaultReactionActive || s == c402::State::Fault;
  const std::uint16_t mask = by_0x4f ? 0x4F : 0x6F;
  HEAVE_FUZZ_CHECK((again & mask) == (sw & mask));
}

bool allowed(c402::State from, c402::State to) {
  using S = c402::State;
  if (from == to) return true;
  switch (from) {
    case S::SwitchOnDisabled:
      return to == S::ReadyToSwitchOn;
    case S::ReadyToSwitchOn:
      return to == S::SwitchedOn || to == S::OperationEnabled || to == S::SwitchOnDisabled;
    case S::SwitchedOn:
      return to == S::OperationEnabled || to == S::ReadyToSwitchOn || to == S::SwitchOnDisabled;
    case S::OperationEnabled:
      return to == S::SwitchedOn || to == S::ReadyToSwitchOn || to == S::SwitchOnDisabled || to == S::QuickStopActive;
    case S::QuickStopActive:
      return to == S::SwitchOnDisabled || to == S::OperationEnabled;
    case S::Fault:
      return to == S::SwitchOnDisabled;
    default:
      return false;  // Not ready and Fault reaction leave only by boot() / fault_reaction_done()
  }
}

bool profile_command(std::uint16_t cw) {
  using namespace c402::controlword;
  return cw == kShutdown || cw == kSwitchOn || cw == kEnableOperation || cw == kDisableVoltage || cw == kQuickStop ||
         cw == kFaultReset;
}

void state_machines(Bytes& in) {
  c402::DeviceStateMachine dev;
  const int max_resets = in.u8() % 5;
  c402::DriveEnabler enabler(max_resets);
  if ((in.u8() & 1) != 0) dev.boot();
  while (in.left() > 0) {
    const std::uint8_t op = in.u8();
    const c402::State before = dev.state();
    switch (op % 8) {
      case 0:
        dev.fault(in.u16());
        break;
      case 1:
        dev.fault_reaction_done();
        break;
      case 2:
        dev.clear_fault_cause();
        break;
      case 3:
        dev.quick_stop_done();
        break;
      case 4:
        HEAVE_FUZZ_CHECK(allowed(before, dev.apply(in.u16())));
        break;
      case 5:
        enabler.quick_stop();
        break;
      case 6:
        enabler.enable();
        break;
      default: {  // one cycle: the enabler on the device's statusword, or on an arbitrary one
        const std::uint16_t sw = (op & 0x80) != 0 ? in.u16() : dev.statusword();
        const bool gave_up = enabler.outcome() == c402::DriveEnabler::Outcome::GaveUp;
        const std::uint16_t cw = enabler.step(sw);
        HEAVE_FUZZ_CHECK(profile_command(cw));
        HEAVE_FUZZ_CHECK(enabler.fault_resets() <= max_resets);
        if (gave_up) HEAVE_FUZZ_CHECK(cw == c402::controlword::kDisableVoltage);
        HEAVE_FUZZ_CHECK(allowed(before, dev.apply(cw)));
        break;
      }
    }
    const c402::State s = dev.state();
    HEAVE_FUZZ_CHECK(s != c402::State::Unknown && c402::decode(dev.statusword()) == s);
    HEAVE_FUZZ_CHECK(dev.power_stage_on() == (s == c402::State::OperationEnabled || s == c402::State::QuickStopActive ||
                                              s == c402::State::FaultReactionActive));
  }
}

bool same(const can_frame& a, const can_frame& b) {
  return a.can_id == b.can_id && a.can_dlc == b.can_dlc && a.can_dlc <= CAN_MAX_DLEN &&
         std::memcmp(a.data, b.data, a.can_dlc) == 0;
}

void frames(Bytes& in) {
  can_frame f{};
  f.can_id = in.u32();
  f.can_dlc = in.u8();
  for (auto& b : f.data) b = in.u8();
  int accepted = 0;
  if (const auto e = parse_emcy(f)) {
    ++accepted;
    HEAVE_FUZZ_CHECK(f.can_id >= 0x081 && f.can_id <= 0x0FF && f.can_dlc == 8);
    HEAVE_FUZZ_CHECK(same(make_emcy(*e), f));
    HEAVE_FUZZ_CHECK(!emcy_class_name(e->error_code).empty());
    char buf[24];
    const std::string_view names = error_register_names(e->error_register, buf, sizeof buf);
    HEAVE_FUZZ_CHECK(!names.empty() && names.size() <= sizeof buf);
  }
  if (const auto h = parse_heartbeat(f)) {
    ++accepted;
    HEAVE_FUZZ_CHECK(f.can_id == heartbeat_id(h->node) && f.can_dlc == 1 && valid_node_id(h->node));
    HEAVE_FUZZ_CHECK(make_heartbeat(h->node, h->state).data[0] == (f.data[0] & 0x7F));
    HEAVE_FUZZ_CHECK(name(h->state) != "unknown NMT state");
  }
  if (const auto n = parse_nmt(f)) {
    ++accepted;
    HEAVE_FUZZ_CHECK(same(make_nmt(n->command, n->node), f));
    HEAVE_FUZZ_CHECK(name(n->command) != "unknown NMT command");
  }
  if (const auto s = parse_sync(f)) {
    ++accepted;
    HEAVE_FUZZ_CHECK(same(make_sync(s->counter), f));
  }
  HEAVE_FUZZ_CHECK(accepted <= 1);  // the id ranges do not overlap
  const CobId c = classify(f.can_id);
  if (c.function != Function::Unknown) HEAVE_FUZZ_CHECK((f.can_id & ~CAN_SFF_MASK) == 0);
}

void candump_line(Bytes& in) {
  std::size_t got = 0;
  const std::uint8_t* p = in.take(in.left(), got);
  const std::string_view line(reinterpret_cast<const char*>(p), got);
  const auto r = parse_candump(line);
  if (!r) return;
  HEAVE_FUZZ_CHECK(r->frame.can_dlc <= CAN_MAX_DLEN && !r->iface.empty());
  char buf[kCandumpLineMax + 16];
  const std::size_t n = format_candump(r->frame, r->time_us, r->iface, buf, sizeof buf);
  HEAVE_FUZZ_CHECK(n > 0 && buf[n - 1] == '\n');
  std::string why;
  const auto again = parse_candump(std::string_view(buf, n - 1), &why);
  HEAVE_FUZZ_CHECK(again.has_value());
  HEAVE_FUZZ_CHECK(again->time_us == r->time_us && again->iface == r->iface && same(again->frame, r->frame));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  switch (in.u8() % 4) {
    case 0:
      statusword(in);
      break;
    case 1:
      state_machines(in);
      break;
    case 2:
      frames(in);
      break;
    default:
      candump_line(in);
      break;
  }
  return 0;
}
