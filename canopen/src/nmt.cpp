#include "heave/canopen/nmt.hpp"

#include "heave/canopen/cob_id.hpp"

namespace heave::canopen {

std::string_view name(NmtCommand c) noexcept {
  switch (c) {
    case NmtCommand::Start:
      return "start";
    case NmtCommand::Stop:
      return "stop";
    case NmtCommand::EnterPreOperational:
      return "enter pre-operational";
    case NmtCommand::ResetNode:
      return "reset node";
    case NmtCommand::ResetCommunication:
      return "reset communication";
  }
  return "unknown NMT command";
}

std::string_view name(NmtState s) noexcept {
  switch (s) {
    case NmtState::BootUp:
      return "boot-up";
    case NmtState::Stopped:
      return "stopped";
    case NmtState::Operational:
      return "operational";
    case NmtState::PreOperational:
      return "pre-operational";
  }
  return "unknown NMT state";
}

std::string_view name(HeartbeatEvent::Kind k) noexcept {
  switch (k) {
    case HeartbeatEvent::Kind::BootUp:
      return "boot-up";
    case HeartbeatEvent::Kind::StateChanged:
      return "state changed";
    case HeartbeatEvent::Kind::Timeout:
      return "heartbeat timeout";
    case HeartbeatEvent::Kind::Resumed:
      return "heartbeat resumed";
  }
  return "unknown heartbeat event";
}

namespace {

can_frame frame(canid_t id, std::uint8_t dlc) noexcept {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = dlc;
  return f;
}

bool plain(const can_frame& f, canid_t id, std::uint8_t dlc) noexcept {
  return f.can_id == id && f.can_dlc == dlc;  // any EFF/RTR/ERR flag makes the id differ
}

bool known_command(std::uint8_t c) noexcept { return c == 0x01 || c == 0x02 || c == 0x80 || c == 0x81 || c == 0x82; }

bool known_state(std::uint8_t s) noexcept { return s == 0x00 || s == 0x04 || s == 0x05 || s == 0x7F; }

}  // namespace

can_frame make_nmt(NmtCommand command, std::uint8_t node) noexcept {
  can_frame f = frame(kNmtId, 2);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

std::optional<NmtRequest> parse_nmt(const can_frame& f) noexcept {
  if (!plain(f, kNmtId, 2) || !known_command(f.data[0]) || f.data[1] > kMaxNodeId) return std::nullopt;
  return NmtRequest{static_cast<NmtCommand>(f.data[0]), f.data[1]};
}

can_frame make_heartbeat(std::uint8_t node, NmtState state) noexcept {
  can_frame f = frame(heartbeat_id(node), 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

std::optional<Heartbeat> parse_heartbeat(const can_frame& f) noexcept {
  const CobId c = classify(f.can_id);
  if (c.function != Function::Heartbeat || f.can_dlc != 1) return std::nullopt;
  const auto s = static_cast<std::uint8_t>(f.data[0] & 0x7F);  // bit 7: node guarding's toggle
  if (!known_state(s)) return std::nullopt;
  return Heartbeat{c.node, static_cast<NmtState>(s)};
}

can_frame make_sync(std::uint8_t counter) noexcept {
  can_frame f = frame(kSyncId, counter == 0 ? 0 : 1);
  f.data[0] = counter;
  return f;
}

std::optional<Sync> parse_sync(const can_frame& f) noexcept {
  if (plain(f, kSyncId, 0)) return Sync{0};
  if (plain(f, kSyncId, 1) && f.data[0] >= 1 && f.data[0] <= kMaxSyncCounter) return Sync{f.data[0]};
  return std::nullopt;
}

bool HeartbeatConsumer::watch(std::uint8_t node, std::int64_t timeout_us) noexcept {
  if (!valid_node_id(node) || timeout_us <= 0) return false;
  if (Slot* s = find(node)) {  // watching it already: a new timeout
    s->timeout_us = timeout_us;
    return true;
  }
  for (Slot& s : slots_) {
    if (s.node == 0) {
      s = Slot{};
      s.node = node;
      s.timeout_us = timeout_us;
      return true;
    }
  }
  return false;
}

std::optional<HeartbeatEvent> HeartbeatConsumer::on_frame(const can_frame& f, std::int64_t now_us) noexcept {
  const auto hb = parse_heartbeat(f);
  if (!hb) return std::nullopt;
  Slot* s = find(hb->node);
  if (s == nullptr) return std::nullopt;
  const bool was_heard = s->heard, was_out = s->timed_out;
  const NmtState before = s->state;
  s->heard = true;
  s->timed_out = false;
  s->last_us = now_us;
  s->state = hb->state;
  using Kind = HeartbeatEvent::Kind;
  if (hb->state == NmtState::BootUp) {
    ++s->boot_ups;
    return HeartbeatEvent{Kind::BootUp, s->node, hb->state};
  }
  if (was_out) return HeartbeatEvent{Kind::Resumed, s->node, hb->state};
  if (!was_heard || before != hb->state) return HeartbeatEvent{Kind::StateChanged, s->node, hb->state};
  return std::nullopt;
}

std::size_t HeartbeatConsumer::poll(std::int64_t now_us, HeartbeatEvent* out, std::size_t cap) noexcept {
  std::size_t n = 0;
  for (Slot& s : slots_) {
    if (n == cap) break;
    if (s.node == 0 || !s.heard || s.timed_out || now_us - s.last_us <= s.timeout_us) continue;
    s.timed_out = true;
    out[n++] = HeartbeatEvent{HeartbeatEvent::Kind::Timeout, s.node, s.state};
  }
  return n;
}

std::optional<NmtState> HeartbeatConsumer::state(std::uint8_t node) const noexcept {
  const Slot* s = find(node);
  if (s == nullptr || !s->heard) return std::nullopt;
  return s->state;
}

bool HeartbeatConsumer::timed_out(std::uint8_t node) const noexcept {
  const Slot* s = find(node);
  return s != nullptr && s->timed_out;
}

unsigned HeartbeatConsumer::boot_ups(std::uint8_t node) const noexcept {
  const Slot* s = find(node);
  return s == nullptr ? 0 : s->boot_ups;
}

const HeartbeatConsumer::Slot* HeartbeatConsumer::find(std::uint8_t node) const noexcept {
  if (node == 0) return nullptr;
  for (const Slot& s : slots_)
    if (s.node == node) return &s;
  return nullptr;
}

HeartbeatConsumer::Slot* HeartbeatConsumer::find(std::uint8_t node) noexcept {
  return const_cast<Slot*>(static_cast<const HeartbeatConsumer*>(this)->find(node));
}

}  // namespace heave::canopen
