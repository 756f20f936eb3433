#include "heave/rig/replay_guard.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace heave::rig {
namespace {

constexpr const char* kMagic = "heave-replay-guard";
constexpr int kVersion = 1;

[[noreturn]] void bad_file(const std::string& path, const std::string& what) {
  throw ReplayStateError("replay state file " + path + ": " + what + "; expected the one line heave-rig writes, \"" +
                         kMagic + " 1 HAS_POLICY POLICY_RUN POLICY_SEQ HAS_COMMAND COMMAND_SEQ\". If it was "
                         "damaged, delete it: the guard then starts empty, and a message recorded before this "
                         "start could be replayed once (docs/hardening.md)");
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

}  // namespace

ReplayGuard::ReplayGuard(std::string state_file) : file_(std::move(state_file)) {
  if (file_.empty()) return;
  errno = 0;
  std::ifstream in(file_);
  if (!in) {
    const int err = errno;
    if (err == ENOENT) return;  // first start with this file: nothing accepted yet
    bad_file(file_, std::string("cannot be read (") + std::strerror(err) + ")");
  }
  std::string line, rest;
  if (!std::getline(in, line)) bad_file(file_, "is empty");
  if (std::getline(in, rest) && !rest.empty()) bad_file(file_, "has more than one line");
  std::istringstream fields(line);
  std::string magic;
  int version = 0, has_p = -1, has_c = -1;
  std::int64_t run = 0, pseq = 0, cseq = 0;
  if (!(fields >> magic >> version >> has_p >> run >> pseq >> has_c >> cseq) || magic != kMagic)
    bad_file(file_, "line \"" + line + "\" is not a replay guard");
  if (version != kVersion) bad_file(file_, "version " + std::to_string(version) + " is not 1");
  if (fields >> rest) bad_file(file_, "line \"" + line + "\" has extra fields");
  if ((has_p != 0 && has_p != 1) || (has_c != 0 && has_c != 1))
    bad_file(file_, "HAS_POLICY and HAS_COMMAND must be 0 or 1");
  has_policy_ = has_p == 1;
  policy_run_ = run;
  policy_seq_ = pseq;
  has_command_ = has_c == 1;
  command_seq_ = cseq;
}

std::string ReplayGuard::check_policy(std::int64_t run_id, std::int64_t seq) const {
  if (!has_policy_ || run_id != policy_run_ || seq > policy_seq_) return "";
  return "replayed: seq " + std::to_string(seq) + " of run " + std::to_string(run_id) +
         " is not above the last accepted seq " + std::to_string(policy_seq_) + " (tag valid)";
}

std::string ReplayGuard::check_command(std::int64_t seq) const {
  if (!has_command_ || seq > command_seq_) return "";
  return "replayed: command seq " + std::to_string(seq) + " is not above the last accepted seq " +
         std::to_string(command_seq_) + " (tag valid)";
}

bool ReplayGuard::accept_policy(std::int64_t run_id, std::int64_t seq) noexcept {
  has_policy_ = true;
  policy_run_ = run_id;
  policy_seq_ = seq;
  return save();
}

bool ReplayGuard::accept_command(std::int64_t seq) noexcept {
  has_command_ = true;
  command_seq_ = seq;
  return save();
}

// Temporary file + rename: a crash leaves the old line or the new one. No fsync: once per flap on
// the rig's flash would wear it; the journal commits the rename within seconds, and a power cut
// inside that window leaves the previous line (a replay window of those seconds' messages).
bool ReplayGuard::save() noexcept {
  if (file_.empty()) return true;
  try {
    char line[160];
    const int n = std::snprintf(line, sizeof line, "%s %d %d %" PRId64 " %" PRId64 " %d %" PRId64 "\n", kMagic,
                                kVersion, has_policy_ ? 1 : 0, policy_run_, policy_seq_, has_command_ ? 1 : 0,
                                command_seq_);
    const std::string tmp = file_ + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) {
      save_error_ = "open(" + tmp + "): " + std::strerror(errno);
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
  } catch (...) {  // std::bad_alloc building a message: the guard in memory still holds
    return false;
  }
}

}  // namespace heave::rig
