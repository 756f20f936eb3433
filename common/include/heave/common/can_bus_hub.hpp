// UnixBusHub: the emulated CAN bus's wire (docs/design.md §3.4). It binds the abstract AF_UNIX
// SOCK_SEQPACKET address @NAME, accepts any number of unix:@NAME clients (up to kMaxClients),
// relays every frame a client sends to every other client, and is itself a Bus participant:
// frames from clients appear in its receive(), and its send() goes to every client. So heave-sim's
// device emulators talk through the hub while heave-rig connects as a client.
// Single-threaded and poll()-driven: receive() and wait_readable() pump the sockets (accept new
// clients, relay, drop clients that hung up); nothing blocks except wait_readable's poll().
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "heave/common/can_bus.hpp"

namespace heave::can {

class UnixBusHub final : public Bus {
 public:
  static constexpr std::size_t kMaxClients = 32;
  static constexpr std::size_t kInboxFrames = 4096;

  // name: "@NAME" or "NAME" (abstract namespace either way). Throws std::runtime_error naming the
  // address when it is taken (another hub runs) or the socket calls fail.
  explicit UnixBusHub(std::string_view name);
  ~UnixBusHub() override;
  UnixBusHub(const UnixBusHub&) = delete;
  UnixBusHub& operator=(const UnixBusHub&) = delete;

  bool send(const can_frame& frame) noexcept override;
  std::size_t send_many(const can_frame* frames, std::size_t n) noexcept override;
  bool receive(can_frame& frame) noexcept override;
  bool wait_readable(std::chrono::microseconds timeout) noexcept override;
  const BusStats& stats() const noexcept override { return stats_; }
  std::string uri() const override { return "unix:@" + name_; }

  // Accept pending clients and relay whatever they sent; never blocks.
  void pump() noexcept;
  std::size_t client_count() const noexcept { return num_clients_; }
  unsigned long long clients_dropped() const noexcept { return clients_dropped_; }

 private:
  static constexpr unsigned kAcceptEvery = 64;  // pumps between accept4() calls while frames flow

  void pump_clients() noexcept;
  void maybe_accept() noexcept;
  void accept_clients() noexcept;
  void read_clients() noexcept;
  void read_client(std::size_t i) noexcept;
  void drop_client(std::size_t i) noexcept;
  void relay(const can_frame* frames, std::size_t n, int from_fd) noexcept;

  std::string name_;
  int listen_fd_ = -1;
  std::array<int, kMaxClients> clients_{};
  std::size_t num_clients_ = 0;
  std::array<can_frame, kInboxFrames> inbox_{};
  std::size_t inbox_head_ = 0, inbox_size_ = 0;
  BusStats stats_;
  unsigned long long clients_dropped_ = 0;
  unsigned pumps_since_accept_ = 0;
};

}  // namespace heave::can
