// Wakeup: an eventfd the control loop signals when the LCM thread has work (a finished trial, a
// filling raw-sample queue), so that thread can block until then instead of polling the queues at
// 1 kHz. In lockstep every needless wake-up of a third thread stalls the tick's round trip on a
// 2-core machine (docs/benchmarks.md, "Speed").
// notify() is one non-blocking write(2): it never blocks, allocates or throws, so the tick may call
// it. Any thread may notify, one thread waits; notifications before a drain() coalesce into one.
#pragma once

namespace heave::rig::io {

class Wakeup {
 public:
  Wakeup();  // throws std::runtime_error naming errno when the kernel refuses an eventfd
  ~Wakeup();
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;

  void notify() noexcept;  // any thread; never blocks
  // Clears the pending notifications; true when there was at least one. Never blocks.
  bool drain() noexcept;
  int fd() const noexcept { return fd_; }  // readable (POLLIN) while a notification is pending

 private:
  int fd_ = -1;
};

}  // namespace heave::rig::io
