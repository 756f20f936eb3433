// One CAN bus interface with backends selected by URI (docs/design.md §3.4):
//   socketcan:IFNAME  the real bus (PF_CAN, SOCK_RAW, CAN_RAW)
//   unix:@NAME        emulated bus: AF_UNIX SOCK_SEQPACKET in the abstract namespace carrying the
//                     same 16-byte struct can_frame; a hub (heave-sim) relays between clients
//   inproc:NAME       in-process bus for unit and integration tests
// send() and receive() never block and never allocate, so the 1 kHz tick may call them.
#pragma once

#include <linux/can.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace heave::can {

struct BusStats {
  unsigned long long frames_sent = 0;
  unsigned long long frames_received = 0;
  unsigned long long send_failures = 0;
  unsigned long long malformed = 0;  // wrong size on the wire
};

class Bus {
 public:
  virtual ~Bus() = default;
  // Queue one frame; false when it could not be sent now (buffer full, link down).
  virtual bool send(const can_frame& frame) noexcept = 0;
  // Queue frames[0..n) in order; returns how many were sent (the rest count as send failures).
  // A backend may hand them to the kernel in one call (unix: sendmmsg), so a burst such as one
  // tick's SYNC + drive command, or the devices' four PDOs, costs one system call, not n.
  virtual std::size_t send_many(const can_frame* frames, std::size_t n) noexcept {
    std::size_t sent = 0;
    for (std::size_t i = 0; i < n; ++i) sent += send(frames[i]) ? 1 : 0;
    return sent;
  }
  // Take one received frame if any; false when none is waiting. Never blocks.
  virtual bool receive(can_frame& frame) noexcept = 0;
  // Take up to `cap` received frames into frames[]; returns how many. Never blocks. Fewer than `cap`
  // means nothing more was waiting when it looked (unix: one recvmmsg rather than a call per frame).
  virtual std::size_t receive_many(can_frame* frames, std::size_t cap) noexcept {
    std::size_t n = 0;
    while (n < cap && receive(frames[n])) ++n;
    return n;
  }
  // Wait until a frame is readable or the timeout passes (not for the tick; for lockstep and tools).
  virtual bool wait_readable(std::chrono::microseconds timeout) noexcept = 0;
  virtual const BusStats& stats() const noexcept = 0;
  virtual std::string uri() const = 0;
  // Kernel receive time of the frame the last receive() returned [us, CLOCK_REALTIME]
  // (socketcan: SO_TIMESTAMP); 0 when the backend has no hardware/kernel timestamp.
  virtual std::int64_t last_rx_time_us() const noexcept { return 0; }
};

// Opens a bus by URI. Throws std::runtime_error naming the URI, the failing call and what to do.
std::unique_ptr<Bus> open_bus(std::string_view uri);

}  // namespace heave::can
