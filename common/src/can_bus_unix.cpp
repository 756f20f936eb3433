// unix:@NAME — the emulated bus: an abstract-namespace AF_UNIX SOCK_SEQPACKET socket carrying
// exactly one 16-byte struct can_frame per datagram. The client backend and UnixBusHub. Bursts go
// through sendmmsg/recvmmsg, and waits spin briefly before blocking (lockstep speed, see below).
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstddef>

#include "heave/common/can_bus_hub.hpp"

#include "can_bus_internal.hpp"

namespace heave::can {
namespace {

constexpr std::size_t kMaxAbstractName = sizeof(sockaddr_un::sun_path) - 1;

std::string strip_at(std::string_view name) { return std::string(name.starts_with('@') ? name.substr(1) : name); }

// Abstract address: sun_path[0] = '\0', then the name (no terminator; the length says where it ends).
socklen_t abstract_addr(const std::string& name, sockaddr_un& addr) {
  addr = sockaddr_un{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path + 1, name.data(), name.size());
  return static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
}

void check_name(std::string_view uri, const std::string& name) {
  if (name.empty() || name.size() > kMaxAbstractName)
    detail::fail(uri, "name check", 0,
                 "an emulated bus is named unix:@NAME with 1.." + std::to_string(kMaxAbstractName) + " characters");
}

// One recvmmsg/sendmmsg moves up to kBatch datagrams: a system call costs about 1 us on a VM, and
// a lockstep tick moves six frames (SYNC + drive command one way, four PDOs the other).
constexpr unsigned kBatch = 16;

// Reads up to `cap` (<= kBatch) waiting datagrams into out[]; returns how many were good frames.
// Wrong-size datagrams are counted in `malformed`; `gone` is set when the peer closed or the socket
// failed (SEQPACKET: a zero-length datagram is end of stream); `full` when all `cap` slots were
// used, i.e. more may be waiting. Never blocks.
unsigned read_frames(int fd, can_frame* out, unsigned cap, unsigned long long& malformed, bool& gone,
                     bool& full) noexcept {
  unsigned char buf[kBatch][CAN_MTU + 1];  // one spare byte each: an oversized datagram shows as too long
  iovec iov[kBatch];
  mmsghdr msgs[kBatch];
  if (cap > kBatch) cap = kBatch;
  for (unsigned i = 0; i < cap; ++i) {
    iov[i] = {buf[i], sizeof buf[i]};
    msgs[i] = mmsghdr{};
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
  }
  const int n = ::recvmmsg(fd, msgs, cap, MSG_DONTWAIT, nullptr);
  full = n == static_cast<int>(cap);
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) gone = true;
    return 0;
  }
  unsigned good = 0;
  for (int i = 0; i < n; ++i) {
    if (msgs[i].msg_len == 0) {
      gone = true;
      break;
    }
    if (msgs[i].msg_len != CAN_MTU || (msgs[i].msg_hdr.msg_flags & MSG_TRUNC) != 0) {
      ++malformed;
      continue;
    }
    std::memcpy(&out[good++], buf[i], CAN_MTU);
  }
  return good;
}

// Sends frames[0..n) as n datagrams, in as few calls as it takes; returns how many went out.
std::size_t write_frames(int fd, const can_frame* frames, std::size_t n) noexcept {
  std::size_t sent = 0;
  while (sent < n) {
    iovec iov[kBatch];
    mmsghdr msgs[kBatch];
    const unsigned k = static_cast<unsigned>(n - sent < kBatch ? n - sent : kBatch);
    for (unsigned i = 0; i < k; ++i) {
      iov[i] = {const_cast<can_frame*>(&frames[sent + i]), CAN_MTU};
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    const int r = ::sendmmsg(fd, msgs, k, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (r <= 0) break;
    sent += static_cast<std::size_t>(r);
    if (static_cast<unsigned>(r) < k) break;  // the peer's buffer is full: the rest are lost, as on a busy bus
  }
  return sent;
}

// In lockstep the answer to a frame usually arrives within a few microseconds, while a blocked
// process woken from another core waits ~20 us on a VM: spin this long on non-blocking reads
// before falling back to poll(). Bounded, so an idle bus costs at most this much CPU per wait.
constexpr std::chrono::microseconds kSpinBeforeBlock{50};

class UnixClientBus final : public Bus {
 public:
  UnixClientBus(std::string uri, int fd) : uri_(std::move(uri)), fd_(fd) {}
  ~UnixClientBus() override { ::close(fd_); }
  UnixClientBus(const UnixClientBus&) = delete;
  UnixClientBus& operator=(const UnixClientBus&) = delete;

  bool send(const can_frame& frame) noexcept override { return send_many(&frame, 1) == 1; }
  std::size_t send_many(const can_frame* frames, std::size_t n) noexcept override {
    const std::size_t sent = up_ ? write_frames(fd_, frames, n) : 0;
    stats_.frames_sent += sent;
    stats_.send_failures += n - sent;
    return sent;
  }
  bool receive(can_frame& frame) noexcept override {
    if (rx_head_ == rx_count_) refill();
    if (rx_head_ == rx_count_) return false;
    frame = rx_[rx_head_++];
    ++stats_.frames_received;
    return true;
  }
  std::size_t receive_many(can_frame* frames, std::size_t cap) noexcept override {
    if (rx_head_ == rx_count_) refill();
    std::size_t n = 0;
    while (n < cap && rx_head_ < rx_count_) frames[n++] = rx_[rx_head_++];
    stats_.frames_received += n;
    return n;
  }
  bool wait_readable(std::chrono::microseconds timeout) noexcept override {
    if (rx_head_ < rx_count_) return true;
    if (!up_) {  // a dead link waits out the timeout rather than spinning on POLLHUP
      ::poll(nullptr, 0, detail::poll_timeout_ms(timeout));
      return false;
    }
    const auto start = std::chrono::steady_clock::now();
    const auto spin_end = start + std::min(timeout, std::chrono::microseconds(kSpinBeforeBlock));
    do {
      refill();
      if (rx_count_ > 0) return true;
      if (!up_) return false;
    } while (std::chrono::steady_clock::now() < spin_end);
    const auto left =
        timeout - std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start);
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, detail::poll_timeout_ms(left)) > 0 && (p.revents & (POLLIN | POLLHUP)) != 0;
  }
  const BusStats& stats() const noexcept override { return stats_; }
  std::string uri() const override { return uri_; }

 private:
  void refill() noexcept {
    rx_head_ = rx_count_ = 0;
    if (!up_) return;
    bool gone = false, full = false;
    rx_count_ = read_frames(fd_, rx_.data(), kBatch, stats_.malformed, gone, full);
    if (gone) up_ = false;  // the hub went away: from now on the bus is silent, like an unplugged cable
  }

  std::string uri_;
  int fd_;
  bool up_ = true;
  std::array<can_frame, kBatch> rx_{};
  unsigned rx_head_ = 0, rx_count_ = 0;
  BusStats stats_;
};

}  // namespace

namespace detail {

std::unique_ptr<Bus> open_unix_client(std::string_view uri, std::string_view name_in) {
  if (!name_in.starts_with('@'))
    fail(uri, "name check", 0, "only abstract-namespace names are supported: write unix:@NAME");
  const std::string name = strip_at(name_in);
  check_name(uri, name);
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) fail(uri, "socket(AF_UNIX, SOCK_SEQPACKET)", errno, "");
  sockaddr_un addr;
  const socklen_t len = abstract_addr(name, addr);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), len) != 0) {
    const int err = errno;
    ::close(fd);
    fail(uri, "connect(@" + name + ")", err,
         err == ECONNREFUSED ? "no hub is listening there: start heave-sim --bus unix:@" + name + " first" : "");
  }
  return std::make_unique<UnixClientBus>(std::string(uri), fd);
}

}  // namespace detail

UnixBusHub::UnixBusHub(std::string_view name_in) : name_(strip_at(name_in)) {
  const std::string uri = "unix:@" + name_;
  check_name(uri, name_);
  listen_fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) detail::fail(uri, "socket(AF_UNIX, SOCK_SEQPACKET)", errno, "");
  sockaddr_un addr;
  const socklen_t len = abstract_addr(name_, addr);
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), len) != 0 ||
      ::listen(listen_fd_, static_cast<int>(kMaxClients)) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    detail::fail(uri, "bind/listen(@" + name_ + ")", err,
                 err == EADDRINUSE ? "another hub (heave-sim) already serves this name; pick another @NAME" : "");
  }
  clients_.fill(-1);
}

UnixBusHub::~UnixBusHub() {
  for (std::size_t i = 0; i < num_clients_; ++i) ::close(clients_[i]);
  ::close(listen_fd_);
}

bool UnixBusHub::send(const can_frame& frame) noexcept { return send_many(&frame, 1) == 1; }

std::size_t UnixBusHub::send_many(const can_frame* frames, std::size_t n) noexcept {
  maybe_accept();
  std::size_t to_all = n;  // frames that reached every client
  for (std::size_t i = 0; i < num_clients_; ++i) {
    const std::size_t sent = write_frames(clients_[i], frames, n);
    if (sent < to_all) to_all = sent;
  }
  stats_.frames_sent += to_all;
  stats_.send_failures += n - to_all;
  return to_all;
}

bool UnixBusHub::receive(can_frame& frame) noexcept {
  if (inbox_size_ == 0) pump_clients();
  if (inbox_size_ == 0) return false;
  frame = inbox_[inbox_head_];
  inbox_head_ = (inbox_head_ + 1) % kInboxFrames;
  --inbox_size_;
  ++stats_.frames_received;
  return true;
}

bool UnixBusHub::wait_readable(std::chrono::microseconds timeout) noexcept {
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + timeout;
  const auto spin_end = start + std::min(timeout, std::chrono::microseconds(kSpinBeforeBlock));
  do {  // see kSpinBeforeBlock
    pump_clients();
    if (inbox_size_ > 0) return true;
  } while (std::chrono::steady_clock::now() < spin_end);
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::microseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    std::array<pollfd, kMaxClients + 1> fds;
    fds[0] = {listen_fd_, POLLIN, 0};
    for (std::size_t i = 0; i < num_clients_; ++i) fds[i + 1] = {clients_[i], POLLIN, 0};
    ::poll(fds.data(), num_clients_ + 1, detail::poll_timeout_ms(left));
    if ((fds[0].revents & POLLIN) != 0) accept_clients();
    pump_clients();
    if (inbox_size_ > 0) return true;
  }
}

void UnixBusHub::pump() noexcept {
  accept_clients();
  read_clients();
}

void UnixBusHub::pump_clients() noexcept {
  maybe_accept();
  read_clients();
}

// accept4() on every pump would be one more system call per frame; a client that connects while
// frames flow is taken within kAcceptEvery pumps, one that connects to a quiet hub by the poll().
void UnixBusHub::maybe_accept() noexcept {
  if (num_clients_ == 0 || ++pumps_since_accept_ >= kAcceptEvery) accept_clients();
}

void UnixBusHub::read_clients() noexcept {
  for (std::size_t i = 0; i < num_clients_;) {
    const std::size_t before = num_clients_;
    read_client(i);
    if (num_clients_ == before) ++i;  // a dropped client's slot now holds the last one: read it next
  }
}

void UnixBusHub::accept_clients() noexcept {
  pumps_since_accept_ = 0;
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    if (num_clients_ == kMaxClients) {  // full: refuse rather than grow (no allocation here)
      ::close(fd);
      ++clients_dropped_;
      continue;
    }
    clients_[num_clients_++] = fd;
  }
}

void UnixBusHub::read_client(std::size_t i) noexcept {
  std::array<can_frame, kBatch> batch;
  for (;;) {
    bool gone = false, full = false;
    const unsigned n = read_frames(clients_[i], batch.data(), kBatch, stats_.malformed, gone, full);
    relay(batch.data(), n, clients_[i]);
    for (unsigned k = 0; k < n; ++k) {
      if (inbox_size_ == kInboxFrames) {  // the hub's own participant is not reading: drop the oldest
        inbox_head_ = (inbox_head_ + 1) % kInboxFrames;
        --inbox_size_;
        ++stats_.send_failures;
      }
      inbox_[(inbox_head_ + inbox_size_) % kInboxFrames] = batch[k];
      ++inbox_size_;
    }
    if (gone) {
      drop_client(i);
      return;
    }
    if (!full) return;  // drained: a further read would only say EAGAIN
  }
}

void UnixBusHub::drop_client(std::size_t i) noexcept {
  ::close(clients_[i]);
  clients_[i] = clients_[num_clients_ - 1];
  clients_[--num_clients_] = -1;
  ++clients_dropped_;
}

void UnixBusHub::relay(const can_frame* frames, std::size_t n, int from_fd) noexcept {
  if (n == 0) return;
  for (std::size_t j = 0; j < num_clients_; ++j)
    if (clients_[j] != from_fd) stats_.send_failures += n - write_frames(clients_[j], frames, n);
}

}  // namespace heave::can
