// Private to common/src: the backends' constructors and small helpers shared by them.
#pragma once

#include <linux/can.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "heave/common/can_bus.hpp"
#include "heave/common/error.hpp"

namespace heave::can::detail {

// The one frame size every backend carries: classic CAN, struct can_frame (docs/design.md §3.4).
static_assert(sizeof(can_frame) == CAN_MTU, "struct can_frame must be exactly CAN_MTU bytes");

// "open_bus("<uri>"): <call> failed: <strerror>. <hint>"
[[noreturn]] inline void fail(std::string_view uri, std::string_view call, int err, std::string_view hint) {
  std::string msg = "open_bus(\"" + std::string(uri) + "\"): " + std::string(call) + " failed";
  if (err != 0) msg += std::string(": ") + std::strerror(err);
  if (!hint.empty()) msg += ". " + std::string(hint);
  throw heave::Error(msg);
}

// Milliseconds for poll(), rounded up so a short positive timeout still waits.
inline int poll_timeout_ms(std::chrono::microseconds timeout) noexcept {
  if (timeout.count() <= 0) return 0;
  const auto ms = (timeout.count() + 999) / 1000;
  return ms > 1000000 ? 1000000 : static_cast<int>(ms);
}

std::unique_ptr<Bus> open_socketcan(std::string_view uri, std::string_view ifname);
// The socketcan: backend on a socket already set up (open_socketcan's last step; it owns fd from
// here on). Tests hand it one end of an AF_UNIX datagram socketpair to drive the read and write
// paths (exact CAN_MTU, CAN FD and truncated datagrams, SO_TIMESTAMP, a full queue) without AF_CAN.
std::unique_ptr<Bus> wrap_socketcan_fd(std::string_view uri, int fd);
std::unique_ptr<Bus> open_unix_client(std::string_view uri, std::string_view name);
std::unique_ptr<Bus> open_inproc(std::string_view uri, std::string_view name);

}  // namespace heave::can::detail
