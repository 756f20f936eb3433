// can-utils' candump -l format (see candump.hpp): formatting, parsing, a reader and the recorder.
#include "heave/canopen/candump.hpp"

#include <net/if.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace heave::canopen {

namespace {

constexpr char kHex[] = "0123456789ABCDEF";
constexpr auto kWriterIdle = std::chrono::milliseconds(5);  // the writer's nap when the ring is empty

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool set_why(std::string* why, std::string text) {
  if (why != nullptr) *why = std::move(text);
  return false;
}

// "(SECONDS.MICROS)" -> microseconds.
bool parse_time(std::string_view t, std::int64_t& us, std::string* why) {
  const auto dot = t.find('.');
  if (t.size() < 3 || t.front() != '(' || t.back() != ')' || dot == std::string_view::npos || t.size() - dot - 2 != 6)
    return set_why(why, "timestamp '" + std::string(t) + "' is not (SECONDS.MICROSECONDS) with six digits of micros");
  if (dot < 2 || dot > 13) return set_why(why, "timestamp '" + std::string(t) + "' has not 1 to 12 digits of seconds");
  std::int64_t s = 0, frac = 0;
  for (std::size_t i = 1; i < t.size() - 1; ++i) {
    if (i == dot) continue;
    if (t[i] < '0' || t[i] > '9')
      return set_why(why, "timestamp '" + std::string(t) + "' is not (SECONDS.MICROSECONDS) in decimal digits");
    (i < dot ? s : frac) = (i < dot ? s : frac) * 10 + (t[i] - '0');
  }
  us = s * 1'000'000 + frac;
  return true;
}

bool parse_frame(std::string_view fr, can_frame& f, std::string* why) {
  const auto hash = fr.find('#');
  if (hash == std::string_view::npos)
    return set_why(why, "frame '" + std::string(fr) + "' has no '#' (expected ID#DATA, e.g. 123#DEADBEEF)");
  const std::string_view id = fr.substr(0, hash), data = fr.substr(hash + 1);
  if (id.size() != 3 && id.size() != 8)
    return set_why(why, "id '" + std::string(id) + "' is not 3 hex digits (11-bit) or 8 (29-bit or error frame)");
  canid_t v = 0;
  for (char c : id) {
    const int h = hex_value(c);
    if (h < 0) return set_why(why, "id '" + std::string(id) + "' is not hexadecimal");
    v = (v << 4) | static_cast<canid_t>(h);
  }
  f = can_frame{};
  if (id.size() == 3) {
    if (v > CAN_SFF_MASK) return set_why(why, "11-bit id '" + std::string(id) + "' is above 7FF");
    f.can_id = v;
  } else {
    f.can_id = (v & CAN_ERR_FLAG) != 0 ? (v & (CAN_ERR_MASK | CAN_ERR_FLAG)) : ((v & CAN_EFF_MASK) | CAN_EFF_FLAG);
  }
  if (!data.empty() && data.front() == '#')
    return set_why(why, "frame '" + std::string(fr) + "' is a CAN FD frame (##); only classic CAN frames are read");
  if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    if ((f.can_id & CAN_ERR_FLAG) != 0)  // can-utils never writes one: an error frame carries data
      return set_why(why, "error frame '" + std::string(fr) + "' cannot be a remote frame (ID#R)");
    f.can_id |= CAN_RTR_FLAG;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8')
      f.can_dlc = static_cast<std::uint8_t>(data[1] - '0');
    else if (data.size() != 1)
      return set_why(why, "remote frame '" + std::string(fr) + "' is not ID#R or ID#R0..8");
    return true;
  }
  std::size_t n = 0;
  for (std::size_t i = 0; i < data.size();) {
    if (data[i] == '.') {  // canplayer accepts dots between bytes
      ++i;
      continue;
    }
    const int hi = hex_value(data[i]), lo = i + 1 < data.size() ? hex_value(data[i + 1]) : -1;
    if (hi < 0 || lo < 0) return set_why(why, "data '" + std::string(data) + "' is not whole bytes of hex digits");
    if (n == CAN_MAX_DLEN) return set_why(why, "data '" + std::string(data) + "' has more than 8 bytes");
    f.data[n++] = static_cast<std::uint8_t>(hi << 4 | lo);
    i += 2;
  }
  f.can_dlc = static_cast<std::uint8_t>(n);
  return true;
}

}  // namespace

std::size_t format_candump(const can_frame& f, std::int64_t time_us, std::string_view iface, char* buf,
                           std::size_t cap) noexcept {
  char head[48];
  const long long s = time_us / 1'000'000, us = time_us % 1'000'000;
  const int hn = std::snprintf(head, sizeof head, "(%010lld.%06lld) ", s, us < 0 ? -us : us);
  if (hn <= 0 || static_cast<std::size_t>(hn) >= sizeof head) return 0;
  const std::uint8_t dlc = f.can_dlc > CAN_MAX_DLEN ? CAN_MAX_DLEN : f.can_dlc;
  const std::size_t need = static_cast<std::size_t>(hn) + iface.size() + 1 + 8 + 1 + 2 * CAN_MAX_DLEN + 2;
  if (need > cap) return 0;
  std::size_t n = 0;
  std::memcpy(buf, head, static_cast<std::size_t>(hn));
  n += static_cast<std::size_t>(hn);
  std::memcpy(buf + n, iface.data(), iface.size());
  n += iface.size();
  buf[n++] = ' ';
  canid_t id;
  int digits;
  if ((f.can_id & CAN_ERR_FLAG) != 0) {
    id = f.can_id & (CAN_ERR_MASK | CAN_ERR_FLAG);
    digits = 8;
  } else if ((f.can_id & CAN_EFF_FLAG) != 0) {
    id = f.can_id & CAN_EFF_MASK;
    digits = 8;
  } else {
    id = f.can_id & CAN_SFF_MASK;
    digits = 3;
  }
  for (int i = digits - 1; i >= 0; --i) buf[n++] = kHex[(id >> (4 * i)) & 0xF];
  buf[n++] = '#';
  if ((f.can_id & CAN_RTR_FLAG) != 0 && (f.can_id & CAN_ERR_FLAG) == 0) {
    buf[n++] = 'R';
    if (dlc > 0) buf[n++] = kHex[dlc];  // can-utils writes a remote frame's non-zero DLC: ID#R3
  } else {
    for (std::uint8_t i = 0; i < dlc; ++i) {
      buf[n++] = kHex[f.data[i] >> 4];
      buf[n++] = kHex[f.data[i] & 0xF];
    }
  }
  buf[n++] = '\n';
  return n;
}

std::optional<CandumpRecord> parse_candump(std::string_view line, std::string* why) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
  const auto a = line.find(' ');
  const auto b = a == std::string_view::npos ? a : line.find(' ', a + 1);
  if (b == std::string_view::npos || line.find(' ', b + 1) != std::string_view::npos) {
    set_why(why, "line '" + std::string(line) + "' is not three fields '(SECONDS.MICROS) IFACE ID#DATA'");
    return std::nullopt;
  }
  CandumpRecord r;
  if (!parse_time(line.substr(0, a), r.time_us, why)) return std::nullopt;
  r.iface = std::string(line.substr(a + 1, b - a - 1));
  if (r.iface.empty() || r.iface.size() >= IFNAMSIZ) {
    set_why(why, "interface '" + r.iface + "' is empty or longer than 15 characters");
    return std::nullopt;
  }
  if (!parse_frame(line.substr(b + 1), r.frame, why)) return std::nullopt;
  return r;
}

CandumpReader::CandumpReader(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "r")) {
  if (file_ == nullptr)
    throw CandumpError("cannot open candump log '" + path + "' for reading: " + std::strerror(errno));
}

CandumpReader::~CandumpReader() {
  if (file_ != nullptr) std::fclose(file_);
}

std::optional<CandumpRecord> CandumpReader::next() {
  char buf[256];
  while (std::fgets(buf, sizeof buf, file_) != nullptr) {
    ++line_;
    std::string_view line(buf);
    if (!line.empty() && line.back() != '\n' && !std::feof(file_))
      throw CandumpError(path_ + ":" + std::to_string(line_) + ": line longer than " + std::to_string(sizeof buf - 1) +
                         " characters: no candump -l line is");
    if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
    if (line.find_first_not_of(" \r\t") == std::string_view::npos) continue;
    std::string why;
    auto r = parse_candump(line, &why);
    if (!r) throw CandumpError(path_ + ":" + std::to_string(line_) + ": " + why);
    return r;
  }
  if (std::ferror(file_)) throw CandumpError("cannot read candump log '" + path_ + "': " + std::strerror(errno));
  return std::nullopt;
}

std::string candump_interface(std::string_view uri) {
  const auto colon = uri.find(':');
  std::string_view name = colon == std::string_view::npos ? uri : uri.substr(colon + 1);
  if (!name.empty() && name.front() == '@') name.remove_prefix(1);  // the abstract namespace's mark
  std::string out(name.substr(0, IFNAMSIZ - 1));
  for (char& c : out) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
    if (!ok) c = '_';
  }
  return out.empty() ? "can0" : out;
}

std::int64_t realtime_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

CandumpRecorder::CandumpRecorder(const std::string& path, std::string iface)
    : path_(path), iface_(std::move(iface)), ring_(std::make_unique<Slot[]>(kRingFrames)) {
  if (iface_.empty() || iface_.size() >= IFNAMSIZ || iface_.find_first_of(" #()") != std::string::npos)
    throw CandumpError("candump interface name '" + iface_ +
                       "' must be 1 to 15 characters without spaces, '#' or "
                       "parentheses (e.g. can0)");
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr)
    throw CandumpError("cannot open candump log '" + path + "' for writing: " + std::strerror(errno));
  writer_ = std::thread([this] { run(); });
}

CandumpRecorder::~CandumpRecorder() { stop(); }

bool CandumpRecorder::record(const can_frame& f, std::int64_t time_us) noexcept {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kRingFrames) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ring_[head % kRingFrames] = Slot{f, time_us};
  head_.store(head + 1, std::memory_order_release);
  return true;
}

std::size_t CandumpRecorder::drain() noexcept {
  std::size_t tail = tail_.load(std::memory_order_relaxed);
  const std::size_t head = head_.load(std::memory_order_acquire);
  const std::size_t n = head - tail;
  char line[kCandumpLineMax + IFNAMSIZ];
  for (; tail != head; ++tail) {
    const Slot& s = ring_[tail % kRingFrames];
    const std::size_t len = format_candump(s.frame, s.time_us, iface_, line, sizeof line);
    if (len == 0 || std::fwrite(line, 1, len, file_) != len) write_failed_.store(true, std::memory_order_relaxed);
    tail_.store(tail + 1, std::memory_order_release);  // the slot is free again
  }
  if (n > 0 && std::fflush(file_) != 0) write_failed_.store(true, std::memory_order_relaxed);
  written_.fetch_add(n, std::memory_order_relaxed);
  return n;
}

void CandumpRecorder::run() noexcept {
  while (!stop_.load(std::memory_order_acquire))
    if (drain() == 0) std::this_thread::sleep_for(kWriterIdle);
  drain();  // what was queued before stop()
}

void CandumpRecorder::stop() {
  if (!writer_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  writer_.join();
  if (std::fclose(file_) != 0) write_failed_.store(true);
  file_ = nullptr;
}

std::int64_t RecordingBus::rx_time() const noexcept {
  const std::int64_t t = inner_->last_rx_time_us();
  return t != 0 ? t : realtime_us();
}

bool RecordingBus::send(const can_frame& frame) noexcept {
  if (!inner_->send(frame)) return false;
  recorder_.record(frame, realtime_us());
  return true;
}

std::size_t RecordingBus::send_many(const can_frame* frames, std::size_t n) noexcept {
  const std::size_t sent = inner_->send_many(frames, n);  // the first `sent` went out, in order
  const std::int64_t t = realtime_us();
  for (std::size_t i = 0; i < sent; ++i) recorder_.record(frames[i], t);
  return sent;
}

bool RecordingBus::receive(can_frame& frame) noexcept {
  if (!inner_->receive(frame)) return false;
  recorder_.record(frame, rx_time());
  return true;
}

std::size_t RecordingBus::receive_many(can_frame* frames, std::size_t cap) noexcept {
  const std::size_t n = inner_->receive_many(frames, cap);
  const std::int64_t t = rx_time();  // a batch's backends stamp the last frame only
  for (std::size_t i = 0; i < n; ++i) recorder_.record(frames[i], t);
  return n;
}

}  // namespace heave::canopen
