#include "heave/rig/io/wakeup.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "heave/common/error.hpp"

namespace heave::rig::io {

Wakeup::Wakeup() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0)
    throw heave::Error(std::string("eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC) failed: ") + std::strerror(errno) +
                       " (the LCM thread's wake-up; is the process out of file descriptors? ulimit -n)");
}

Wakeup::~Wakeup() {
  if (fd_ >= 0) ::close(fd_);
}

void Wakeup::notify() noexcept {
  const std::uint64_t one = 1;
  // The only failure of a non-blocking eventfd write is EAGAIN at a counter of 2^64 - 2, which
  // still leaves the fd readable: the waiter wakes either way, so the result is not needed.
  [[maybe_unused]] const ssize_t n = ::write(fd_, &one, sizeof one);
}

bool Wakeup::drain() noexcept {
  std::uint64_t count = 0;
  return ::read(fd_, &count, sizeof count) == static_cast<ssize_t>(sizeof count) && count > 0;
}

}  // namespace heave::rig::io
