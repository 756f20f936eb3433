// inproc:NAME — an in-process bus for tests and `heave simulate`: a registry of named buses, each
// open() a participant with its own fixed-size lock-free ring (Vyukov's bounded MPMC queue, used as
// multi-producer/single-consumer). send() pushes into every other participant's ring and never
// blocks or allocates; a full ring drops the frame and counts a send failure, as a CAN controller
// with a full RX FIFO would. wait_readable() sleeps on a futex the senders wake.
#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <map>
#include <mutex>

#include "can_bus_internal.hpp"

namespace heave::can::detail {
namespace {

constexpr std::size_t kRingFrames = 1024;  // power of two
constexpr std::size_t kMaxParticipants = 16;

class FrameRing {
 public:
  FrameRing() {
    for (std::size_t i = 0; i < kRingFrames; ++i) cells_[i].seq.store(i, std::memory_order_relaxed);
  }
  bool push(const can_frame& f) noexcept {
    std::size_t pos = tail_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& c = cells_[pos & (kRingFrames - 1)];
      const std::size_t seq = c.seq.load(std::memory_order_acquire);
      const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos);
      if (diff == 0) {
        if (tail_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          c.frame = f;
          c.seq.store(pos + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // full
      } else {
        pos = tail_.load(std::memory_order_relaxed);
      }
    }
  }
  bool pop(can_frame& f) noexcept {  // single consumer
    const std::size_t pos = head_.load(std::memory_order_relaxed);
    Cell& c = cells_[pos & (kRingFrames - 1)];
    if (c.seq.load(std::memory_order_acquire) != pos + 1) return false;
    f = c.frame;
    c.seq.store(pos + kRingFrames, std::memory_order_release);
    head_.store(pos + 1, std::memory_order_relaxed);
    return true;
  }
  bool empty() const noexcept {
    const std::size_t pos = head_.load(std::memory_order_relaxed);
    return cells_[pos & (kRingFrames - 1)].seq.load(std::memory_order_acquire) != pos + 1;
  }

 private:
  struct Cell {
    std::atomic<std::size_t> seq;
    can_frame frame;
  };
  std::array<Cell, kRingFrames> cells_;
  alignas(64) std::atomic<std::size_t> tail_{0};
  alignas(64) std::atomic<std::size_t> head_{0};
};

struct Slot {
  std::atomic<bool> active{false};
  std::atomic<std::uint32_t> signal{0};  // futex word: bumped on every push
  std::atomic<std::uint32_t> waiting{0};
  FrameRing ring;
};

// One named bus. Slots are fixed for the bus's life, so a sender never touches freed memory.
struct InprocWire {
  std::array<Slot, kMaxParticipants> slots;
};

std::mutex g_registry_mutex;  // taken only by open and close, never by send/receive
std::map<std::string, std::weak_ptr<InprocWire>, std::less<>> g_registry;

void futex_wake(std::atomic<std::uint32_t>& word) noexcept {
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
}
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::chrono::microseconds t) noexcept {
  timespec ts{static_cast<time_t>(t.count() / 1000000), static_cast<long>((t.count() % 1000000) * 1000)};
  ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, expected, &ts, nullptr, 0);
}

class InprocBus final : public Bus {
 public:
  InprocBus(std::string uri, std::shared_ptr<InprocWire> wire, std::size_t self)
      : uri_(std::move(uri)), wire_(std::move(wire)), self_(self) {}
  ~InprocBus() override {
    std::lock_guard lock(g_registry_mutex);
    wire_->slots[self_].active.store(false, std::memory_order_release);
    can_frame f;
    while (wire_->slots[self_].ring.pop(f)) {
    }  // the next owner of the slot starts empty
  }
  InprocBus(const InprocBus&) = delete;
  InprocBus& operator=(const InprocBus&) = delete;

  bool send(const can_frame& frame) noexcept override {
    bool all = true;
    for (std::size_t i = 0; i < kMaxParticipants; ++i) {
      Slot& s = wire_->slots[i];
      if (i == self_ || !s.active.load(std::memory_order_acquire)) continue;
      if (!s.ring.push(frame)) {
        all = false;
        continue;
      }
      s.signal.fetch_add(1, std::memory_order_seq_cst);
      if (s.waiting.load(std::memory_order_seq_cst) != 0) futex_wake(s.signal);
    }
    if (all)
      ++stats_.frames_sent;
    else
      ++stats_.send_failures;
    return all;
  }
  bool receive(can_frame& frame) noexcept override {
    if (!wire_->slots[self_].ring.pop(frame)) return false;
    ++stats_.frames_received;
    return true;
  }
  bool wait_readable(std::chrono::microseconds timeout) noexcept override {
    Slot& s = wire_->slots[self_];
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (!s.ring.empty()) return true;
      const auto left =
          std::chrono::duration_cast<std::chrono::microseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      const std::uint32_t seen = s.signal.load(std::memory_order_seq_cst);
      s.waiting.store(1, std::memory_order_seq_cst);
      if (s.ring.empty()) futex_wait(s.signal, seen, left);
      s.waiting.store(0, std::memory_order_seq_cst);
    }
  }
  const BusStats& stats() const noexcept override { return stats_; }
  std::string uri() const override { return uri_; }

 private:
  std::string uri_;
  std::shared_ptr<InprocWire> wire_;
  std::size_t self_;
  BusStats stats_;
};

}  // namespace

std::unique_ptr<Bus> open_inproc(std::string_view uri, std::string_view name) {
  std::lock_guard lock(g_registry_mutex);
  auto it = g_registry.find(name);
  std::shared_ptr<InprocWire> wire = it == g_registry.end() ? nullptr : it->second.lock();
  if (!wire) {
    wire = std::make_shared<InprocWire>();
    g_registry.insert_or_assign(std::string(name), wire);
  }
  for (std::size_t i = 0; i < kMaxParticipants; ++i) {
    bool expected = false;
    if (wire->slots[i].active.compare_exchange_strong(expected, true, std::memory_order_acq_rel))
      return std::make_unique<InprocBus>(std::string(uri), wire, i);
  }
  fail(uri, "open", 0, "an in-process bus has at most " + std::to_string(kMaxParticipants) + " participants");
}

}  // namespace heave::can::detail
