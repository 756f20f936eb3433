// SpscQueue: bounded single-producer single-consumer queue (lock-free, no allocation after construction):
// the hand-off between the 1 kHz tick and the LCM thread. T must be copy-assignable; push/pop are
// wait-free and noexcept as long as T's copy is (the lcm types used here are plain structs).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>

namespace heave::rig {

template <class T, std::size_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");

 public:
  // Producer only. False (and the item dropped) when full.
  bool push(const T& item) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= Capacity) return false;
    slots_[head & (Capacity - 1)] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer only. False when empty.
  bool pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::size_t size_approx() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr std::size_t capacity() noexcept { return Capacity; }

 private:
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  std::array<T, Capacity> slots_{};
};

// Latest-value hand-off (lock-free triple buffer): the writer publishes whole values, the reader
// always gets the newest complete one; neither ever waits. One writer thread, one reader thread.
template <class T>
class TripleBuffer {
 public:
  // Writer only.
  void publish(const T& value) noexcept {
    slots_[back_] = value;
    const unsigned prev = middle_.exchange(back_ | kDirty, std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }
  // Reader only. False when nothing new was published since the last read (out untouched).
  bool read(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kDirty) == 0) return false;
    const unsigned prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = prev & kIndex;
    out = slots_[front_];
    return true;
  }

 private:
  static constexpr unsigned kDirty = 4u, kIndex = 3u;
  std::array<T, 3> slots_{};
  unsigned back_ = 0;  // writer's
  alignas(64) std::atomic<unsigned> middle_{1};
  alignas(64) unsigned front_ = 2;  // reader's
};

}  // namespace heave::rig
