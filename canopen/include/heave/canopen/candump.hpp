// can-utils' log format, the one `candump -l` writes and `canplayer` reads (docs/can.md,
// "CANopen library"): one frame a line, `(SECONDS.MICROS) IFACE ID#DATA`, e.g.
//   (1700000000.123456) can0 123#DEADBEEF
// ID is three hex digits for an 11-bit frame and eight for a 29-bit one (an error frame: eight
// digits with CAN_ERR_FLAG, 20000000h, set); `ID#R` is a remote frame. CAN FD (`ID##...`) is
// not used on the rig's bus and is refused by the reader.
//
// CandumpRecorder writes such a log off the caller's thread: record() copies the frame into a
// lock-free single-producer ring and never blocks, allocates or touches the file; a writer
// thread drains the ring into the file. RecordingBus wraps a heave::can::Bus and records every frame
// sent and received through it, so a 1 kHz loop can log its bus without doing file I/O.
#pragma once

#include <linux/can.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>

#include "heave/common/can_bus.hpp"
#include "heave/common/error.hpp"

namespace heave::canopen {

class CandumpError : public heave::Error {
 public:
  using heave::Error::Error;
};

constexpr std::size_t kCandumpLineMax = 64;  // "(" 10+1+6 ") " 15 " " 8 "#" 16 "\n" fits easily

// Formats one line, newline included, into buf[0..cap); returns its length, 0 when it does not
// fit. No allocation: the writer thread and tests call it.
std::size_t format_candump(const can_frame& f, std::int64_t time_us, std::string_view iface, char* buf,
                           std::size_t cap) noexcept;

struct CandumpRecord {
  std::int64_t time_us = 0;  // microseconds since the epoch (CLOCK_REALTIME)
  std::string iface;
  can_frame frame{};
};
// Parses one line (without its newline). nullopt and *why set to what was wrong and what was
// expected when the line is not a candump -l line.
std::optional<CandumpRecord> parse_candump(std::string_view line, std::string* why = nullptr);

// Reads a candump -l file line by line; blank lines are skipped.
class CandumpReader {
 public:
  explicit CandumpReader(const std::string& path);  // CandumpError when it cannot be opened
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;
  // The next record; nullopt at the end. CandumpError naming file:line and the fault on a bad line.
  std::optional<CandumpRecord> next();

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  long line_ = 0;
};

class CandumpRecorder {
 public:
  static constexpr std::size_t kRingFrames = 8192;  // 8 s of the rig's ~1000 frames/s at a stalled disk

  // Opens (truncates) `path` and starts the writer thread. CandumpError when the file cannot be
  // opened. `iface` is the interface name written on every line (can0, vcan0, heave...).
  CandumpRecorder(const std::string& path, std::string iface);
  ~CandumpRecorder();  // stop()
  CandumpRecorder(const CandumpRecorder&) = delete;
  CandumpRecorder& operator=(const CandumpRecorder&) = delete;

  // From one thread only (the ring has a single producer). false when the ring is full: the frame
  // is counted as dropped, never waited for.
  bool record(const can_frame& f, std::int64_t time_us) noexcept;
  // Writes what is queued, closes the file and joins the writer. Idempotent.
  void stop();

  unsigned long long recorded() const noexcept { return written_.load(std::memory_order_relaxed); }
  unsigned long long dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  bool write_failed() const noexcept { return write_failed_.load(std::memory_order_relaxed); }
  const std::string& path() const noexcept { return path_; }

 private:
  struct Slot {
    can_frame frame;
    std::int64_t time_us;
  };
  void run() noexcept;
  std::size_t drain() noexcept;

  std::string path_, iface_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<Slot[]> ring_;
  alignas(64) std::atomic<std::size_t> head_{0};  // written by the producer
  alignas(64) std::atomic<std::size_t> tail_{0};  // written by the writer thread
  std::atomic<bool> stop_{false}, write_failed_{false};
  std::atomic<unsigned long long> written_{0}, dropped_{0};
  std::thread writer_;
};

// The interface name a log of bus `uri` carries: socketcan:can0 -> can0, unix:@heave -> heave,
// inproc:x -> x; shortened to 15 characters, characters other than [A-Za-z0-9_.-] made '_'.
std::string candump_interface(std::string_view bus_uri);

// Microseconds since the epoch now (CLOCK_REALTIME, a vDSO call: no system call, no lock).
std::int64_t realtime_us() noexcept;

// A Bus that forwards to `inner` and records each frame sent (after the inner bus took it) and
// received, timestamped with the kernel's receive time where the backend has one.
class RecordingBus final : public heave::can::Bus {
 public:
  RecordingBus(std::unique_ptr<heave::can::Bus> inner, CandumpRecorder& recorder) noexcept
      : inner_(std::move(inner)), recorder_(recorder) {}

  bool send(const can_frame& frame) noexcept override;
  std::size_t send_many(const can_frame* frames, std::size_t n) noexcept override;
  bool receive(can_frame& frame) noexcept override;
  std::size_t receive_many(can_frame* frames, std::size_t cap) noexcept override;
  bool wait_readable(std::chrono::microseconds timeout) noexcept override { return inner_->wait_readable(timeout); }
  const heave::can::BusStats& stats() const noexcept override { return inner_->stats(); }
  std::string uri() const override { return inner_->uri(); }
  std::int64_t last_rx_time_us() const noexcept override { return inner_->last_rx_time_us(); }

 private:
  std::int64_t rx_time() const noexcept;
  std::unique_ptr<heave::can::Bus> inner_;
  CandumpRecorder& recorder_;
};

}  // namespace heave::canopen
