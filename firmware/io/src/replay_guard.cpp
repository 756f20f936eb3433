#include "heave/rig/io/replay_guard.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace heave::rig::io {
namespace {

constexpr const char* kMagic = "heave-replay-guard";
constexpr int kVersion = 1;
constexpr std::size_t kMaxFileBytes = 256;  // the line is < 120 bytes

[[noreturn]] void bad_file(const std::string& path, const std::string& what) {
  throw ReplayStateError("replay state file " + path + ": " + what + "; expected the one line heave-rig writes, \"" +
                         kMagic +
                         " 1 HAS_POLICY POLICY_RUN POLICY_SEQ HAS_COMMAND COMMAND_SEQ HAS_RUN RUN\" and "
                         "a newline. If it was damaged, delete it: the guard then starts empty, and a message "
                         "recorded before this start could be replayed once (docs/hardening.md)");
}

// The whole file into `text`; false when it does not exist; throws ReplayStateError on any other error.
bool read_small_file(const std::string& path, std::string& text) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) return false;
    bad_file(path, std::string("cannot be opened (") + std::strerror(err) + ")");
  }
  char buf[kMaxFileBytes + 1];
  std::size_t n = 0;
  for (;;) {
    const ssize_t r = ::read(fd, buf + n, sizeof buf - n);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      const int err = errno;
      ::close(fd);
      bad_file(path, std::string("cannot be read (") + std::strerror(err) + ")");
    }
    if (r == 0 || (n += static_cast<std::size_t>(r)) == sizeof buf) break;
  }
  ::close(fd);
  if (n > kMaxFileBytes) bad_file(path, "is longer than " + std::to_string(kMaxFileBytes) + " bytes");
  text.assign(buf, n);
  return true;
}

bool write_all(int fd, const char* p, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool flag(int v, bool& out) {
  out = v == 1;
  return v == 0 || v == 1;
}

}  // namespace

ReplayGuard::ReplayGuard(std::string state_file) : file_(std::move(state_file)) {
  std::string text;
  if (file_.empty() || !read_small_file(file_, text)) return;  // none: first start with this file
  // Exactly one line, newline-terminated: a write cut short (a power cut on a file system that
  // does not order data before the rename) must not load as a smaller seq.
  if (text.empty() || text.back() != '\n' || text.find('\n') != text.size() - 1)
    bad_file(file_, text.empty() ? "is empty" : "is not exactly one newline-terminated line");
  const std::string line = text.substr(0, text.size() - 1);
  std::istringstream fields(line);
  std::string magic, rest;
  int version = 0, has_p = -1, has_c = -1, has_r = -1;
  std::int64_t prun = 0, pseq = 0, cseq = 0, run = 0;
  if (!(fields >> magic >> version) || magic != kMagic) bad_file(file_, "line \"" + line + "\" is not a replay guard");
  if (version != kVersion) bad_file(file_, "version " + std::to_string(version) + " is not 1");
  if (!(fields >> has_p >> prun >> pseq >> has_c >> cseq >> has_r >> run))
    bad_file(file_, "line \"" + line + "\" has too few fields or one that is not an integer");
  if (fields >> rest) bad_file(file_, "line \"" + line + "\" has extra fields");
  if (!flag(has_p, has_policy_) || !flag(has_c, has_command_) || !flag(has_r, has_run_))
    bad_file(file_, "HAS_POLICY, HAS_COMMAND and HAS_RUN must be 0 or 1");
  policy_run_ = prun;
  policy_seq_ = pseq;
  command_seq_ = cseq;
  run_ = run;
}

Rejection ReplayGuard::check_policy(std::int64_t run_id, std::int64_t seq) const {
  if (has_run_ && run_id != run_)
    return "run " + std::to_string(run_id) + " is not the run " + std::to_string(run_) +
           " of the last accepted CENTER/START (tag valid; a recorded policy of another run?)";
  if (!has_policy_ || run_id != policy_run_ || seq > policy_seq_) return std::nullopt;
  return "replayed: seq " + std::to_string(seq) + " of run " + std::to_string(run_id) +
         " is not above the last accepted seq " + std::to_string(policy_seq_) + " (tag valid)";
}

Rejection ReplayGuard::check_command(std::int64_t seq) const {
  if (!has_command_ || seq > command_seq_) return std::nullopt;
  return "replayed: command seq " + std::to_string(seq) + " is not above the last accepted seq " +
         std::to_string(command_seq_) + " (tag valid)";
}

bool ReplayGuard::accept_policy(std::int64_t run_id, std::int64_t seq) noexcept {
  has_policy_ = true;
  policy_run_ = run_id;
  policy_seq_ = seq;
  return save();
}

bool ReplayGuard::accept_command(std::int64_t seq, std::int64_t run_id, bool names_run) noexcept {
  has_command_ = true;
  command_seq_ = seq;
  if (names_run) {
    has_run_ = true;
    run_ = run_id;
  }
  return save();
}

// A temporary file renamed over the state file. No fsync: once per flap would wear the rig's
// flash. On ext4 with its default options (data=ordered, auto_da_alloc) a power cut leaves the
// old line or the new one; elsewhere the file may come back empty or cut, and the rig then
// refuses to start, naming it (fail closed).
bool ReplayGuard::save() noexcept {
  if (file_.empty()) return true;
  try {
    char line[200];
    const int n = std::snprintf(line, sizeof line, "%s %d %d %" PRId64 " %" PRId64 " %d %" PRId64 " %d %" PRId64 "\n",
                                kMagic, kVersion, has_policy_ ? 1 : 0, policy_run_, policy_seq_, has_command_ ? 1 : 0,
                                command_seq_, has_run_ ? 1 : 0, run_);
    std::string tmp = file_ + ".XXXXXX";  // mkstemp: mode 0600, a name no other writer shares
    const int fd = ::mkstemp(tmp.data());
    if (fd < 0) {
      save_error_ = "mkstemp(" + tmp + "): " + std::strerror(errno);
      return false;
    }
    const bool written = write_all(fd, line, static_cast<std::size_t>(n));
    const int write_errno = errno;
    if (::close(fd) != 0 || !written) {
      save_error_ = "write(" + tmp + "): " + std::strerror(written ? errno : write_errno);
      ::unlink(tmp.c_str());
      return false;
    }
    if (::rename(tmp.c_str(), file_.c_str()) != 0) {
      save_error_ = "rename(" + tmp + ", " + file_ + "): " + std::strerror(errno);
      ::unlink(tmp.c_str());
      return false;
    }
    save_error_.clear();
    return true;
  } catch (...) {                   // std::bad_alloc building a name or a message: the guard in memory still holds
    save_error_ = "out of memory";  // fits the small-string buffer: no allocation
    return false;
  }
}

}  // namespace heave::rig::io
