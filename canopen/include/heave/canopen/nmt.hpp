// CiA 301 network management: the NMT commands a master sends (id 0x000), the NMT states a node
// reports in its heartbeat (0x700 + node, one byte), SYNC frames, and a heartbeat consumer that
// watches up to kMaxConsumed nodes with a timeout each and reports boot-ups, state changes and
// timeouts (docs/can.md, "CANopen library"). Nothing here allocates, locks or throws.
#pragma once

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace heave::canopen {

enum class NmtCommand : std::uint8_t {
  Start = 0x01,  // -> Operational
  Stop = 0x02,   // -> Stopped
  EnterPreOperational = 0x80,
  ResetNode = 0x81,
  ResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t {
  BootUp = 0x00,  // the one heartbeat a node sends when it has finished initialising
  Stopped = 0x04,
  Operational = 0x05,
  PreOperational = 0x7F,
};

std::string_view name(NmtCommand c) noexcept;
std::string_view name(NmtState s) noexcept;

// NMT command to one node, or to all with node 0. DLC 2: [command, node].
can_frame make_nmt(NmtCommand command, std::uint8_t node) noexcept;
struct NmtRequest {
  NmtCommand command{};
  std::uint8_t node = 0;  // 0 = all nodes
};
std::optional<NmtRequest> parse_nmt(const can_frame& f) noexcept;

// Heartbeat: DLC 1, the state in bits 0..6 (bit 7 is node guarding's toggle, 0 in heartbeats).
can_frame make_heartbeat(std::uint8_t node, NmtState state) noexcept;
struct Heartbeat {
  std::uint8_t node = 0;
  NmtState state{};
};
std::optional<Heartbeat> parse_heartbeat(const can_frame& f) noexcept;

// SYNC: DLC 0, or DLC 1 with a counter 1..240 (CiA 301, object 1019h).
constexpr std::uint8_t kMaxSyncCounter = 240;
can_frame make_sync(std::uint8_t counter) noexcept;  // counter 0 = no counter (DLC 0)
struct Sync {
  std::uint8_t counter = 0;  // 0 when the SYNC carries none
};
std::optional<Sync> parse_sync(const can_frame& f) noexcept;

struct HeartbeatEvent {
  enum class Kind : std::uint8_t { BootUp, StateChanged, Timeout, Resumed };
  Kind kind{};
  std::uint8_t node = 0;
  NmtState state{};  // the state heard (for Timeout: the last one heard)
};
std::string_view name(HeartbeatEvent::Kind k) noexcept;

// A heartbeat consumer (CiA 301 object 1016h): monitors a node from its first heartbeat on; a node
// silent for longer than its timeout is reported once, and again as Resumed when it is heard anew.
// Times are the caller's monotonic clock in microseconds, so the class reads no clock itself.
class HeartbeatConsumer {
 public:
  static constexpr std::size_t kMaxConsumed = 16;

  // false when the table is full, the node id is not 1..127 or the timeout is not > 0.
  bool watch(std::uint8_t node, std::int64_t timeout_us) noexcept;
  // A frame off the bus: an event when it is a heartbeat of a watched node that tells something
  // new (a boot-up, a state change, a node heard again after its timeout); nullopt otherwise.
  std::optional<HeartbeatEvent> on_frame(const can_frame& f, std::int64_t now_us) noexcept;
  // Writes the nodes that timed out since the last call into out[0..cap); returns how many.
  std::size_t poll(std::int64_t now_us, HeartbeatEvent* out, std::size_t cap) noexcept;

  // The last state heard of `node`, nullopt before its first heartbeat or when it is not watched.
  std::optional<NmtState> state(std::uint8_t node) const noexcept;
  bool timed_out(std::uint8_t node) const noexcept;
  unsigned boot_ups(std::uint8_t node) const noexcept;

 private:
  struct Slot {
    std::uint8_t node = 0;  // 0 = free
    std::int64_t timeout_us = 0;
    std::int64_t last_us = 0;
    bool heard = false, timed_out = false;
    NmtState state{};
    unsigned boot_ups = 0;
  };
  const Slot* find(std::uint8_t node) const noexcept;
  Slot* find(std::uint8_t node) noexcept;
  std::array<Slot, kMaxConsumed> slots_{};
};

}  // namespace heave::canopen
