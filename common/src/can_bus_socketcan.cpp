// socketcan:IFNAME — the real bus, opened as can-utils' candump.c does: PF_CAN/SOCK_RAW/CAN_RAW,
// CAN_RAW_FILTER for the rig's ids, CAN_RAW_ERR_FILTER, O_NONBLOCK, SO_TIMESTAMP, and an exact
// CAN_MTU check on every read and write.
#include <fcntl.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdint>

#include "can_bus_internal.hpp"

namespace heave::can::detail {
namespace {

// Standard data frames only (no EFF, no RTR) of the CANopen functions the protocol uses, for node
// ids 0..7 (rig.toml's node ids are 1..7, docs/can.md "Configuration"): NMT 0x000, SYNC/EMCY
// 0x080-0x087, TPDO1 0x180-0x187, RPDO1 0x200-0x207, TPDO2 0x280-0x287, SDO 0x580-0x587 and
// 0x600-0x607, heartbeat 0x700-0x707.
constexpr canid_t kGroupMask = CAN_EFF_FLAG | CAN_RTR_FLAG | 0x7F8u;
constexpr can_filter kRigFilters[] = {{0x000u, CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK},
                                      {0x080u, kGroupMask},
                                      {0x180u, kGroupMask},
                                      {0x200u, kGroupMask},
                                      {0x280u, kGroupMask},
                                      {0x580u, kGroupMask},
                                      {0x600u, kGroupMask},
                                      {0x700u, kGroupMask}};
// Error classes the rig turns into faults: bus-off, controller problems (RX/TX overflow, error
// warning/passive), TX timeout, and the restart after bus-off.
constexpr can_err_mask_t kErrMask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_TX_TIMEOUT | CAN_ERR_RESTARTED;

class SocketCanBus final : public Bus {
 public:
  SocketCanBus(std::string uri, int fd) : uri_(std::move(uri)), fd_(fd) {}
  ~SocketCanBus() override { ::close(fd_); }
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  bool send(const can_frame& frame) noexcept override {
    const ssize_t n = ::write(fd_, &frame, CAN_MTU);
    if (n != static_cast<ssize_t>(CAN_MTU)) {  // EAGAIN (TX queue full), ENOBUFS, ENETDOWN, short write
      ++stats_.send_failures;
      return false;
    }
    ++stats_.frames_sent;
    return true;
  }

  bool receive(can_frame& frame) noexcept override {
    for (;;) {
      iovec iov{&frame, sizeof frame};
      alignas(cmsghdr) char ctrl[CMSG_SPACE(sizeof(timeval))];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = ctrl;
      msg.msg_controllen = sizeof ctrl;
      const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (n < 0) return false;  // EAGAIN: nothing waiting; other errors surface as silence -> timeouts
      if (n != static_cast<ssize_t>(CAN_MTU) || (msg.msg_flags & MSG_TRUNC) != 0) {
        ++stats_.malformed;  // CAN FD or truncated: not part of this protocol
        continue;
      }
      rx_time_us_ = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
          timeval tv;
          std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
          rx_time_us_ = std::int64_t{tv.tv_sec} * 1000000 + tv.tv_usec;
        }
      }
      ++stats_.frames_received;
      return true;
    }
  }

  bool wait_readable(std::chrono::microseconds timeout) noexcept override {
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, poll_timeout_ms(timeout)) > 0 && (p.revents & POLLIN) != 0;
  }
  const BusStats& stats() const noexcept override { return stats_; }
  std::string uri() const override { return uri_; }
  std::int64_t last_rx_time_us() const noexcept override { return rx_time_us_; }

 private:
  std::string uri_;
  int fd_;
  BusStats stats_;
  std::int64_t rx_time_us_ = 0;
};

void set_opt(std::string_view uri, int fd, int level, int opt, const void* val, socklen_t len, const char* what) {
  if (::setsockopt(fd, level, opt, val, len) != 0) {
    const int err = errno;
    ::close(fd);
    fail(uri, what, err, "");
  }
}

}  // namespace

std::unique_ptr<Bus> open_socketcan(std::string_view uri, std::string_view ifname) {
  if (ifname.size() >= IFNAMSIZ)
    fail(uri, "interface name check", 0,
         "an interface name has at most " + std::to_string(IFNAMSIZ - 1) + " characters");
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT)
      fail(uri, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", err,
           "This kernel has no AF_CAN (SocketCAN) support. Load the modules with "
           "\"sudo modprobe can can_raw vcan\" (for a virtual bus: \"sudo ip link add dev vcan0 type vcan && "
           "sudo ip link set up vcan0\"), or use the emulated bus --bus unix:@NAME with heave-sim");
    fail(uri, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", err, "");
  }
  const std::string name(ifname);
  const unsigned ifindex = ::if_nametoindex(name.c_str());
  if (ifindex == 0) {
    const int err = errno;
    ::close(fd);
    fail(uri, "if_nametoindex(\"" + name + "\")", err,
         "no CAN interface of that name; list them with \"ip -details link show type can\" (or type vcan)");
  }
  set_opt(uri, fd, SOL_CAN_RAW, CAN_RAW_FILTER, kRigFilters, sizeof kRigFilters, "setsockopt(CAN_RAW_FILTER)");
  set_opt(uri, fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &kErrMask, sizeof kErrMask, "setsockopt(CAN_RAW_ERR_FILTER)");
  const int on = 1;
  set_opt(uri, fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on, "setsockopt(SO_TIMESTAMP)");
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    const int err = errno;
    ::close(fd);
    fail(uri, "fcntl(O_NONBLOCK)", err, "");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    fail(uri, "bind(" + name + ")", err, "is the interface up? \"sudo ip link set up " + name + "\"");
  }
  return wrap_socketcan_fd(uri, fd);
}

std::unique_ptr<Bus> wrap_socketcan_fd(std::string_view uri, int fd) {
  return std::make_unique<SocketCanBus>(std::string(uri), fd);
}

}  // namespace heave::can::detail
