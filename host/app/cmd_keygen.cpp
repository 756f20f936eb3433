// heave keygen: the HMAC key of the host link (docs/hardening.md). Either a fresh key for a rig
// (`--out FILE`), or the key the rig's package made at install, fetched over ssh (`--from TARGET`)
// so the host signs with the same key. Exit 0: written; 2: bad usage or a key file in the way; 1:
// ssh failed or the rig's key could not be read.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "heave/auth/auth.hpp"

#include "commands.hpp"

namespace heave::cli {
namespace {

constexpr const char* kRigKeyPath = "/etc/heave/rig.key";  // where the heave-rig package makes it (postinst)
constexpr std::size_t kMaxKeyFileChars = 4096;             // a key file is 129 characters at most

struct KeygenOptions {
  std::string out;
  std::string from;  // ssh target, e.g. root@rig1
  std::string remote_key = kRigKeyPath;
  std::vector<std::string> ssh_args;  // passed to ssh before the target (-p 2222, -i FILE, -o ...)
  int bytes = 32;
};

// The remote path goes into the remote shell's command line: plain path characters only.
void check_remote_path(const std::string& p) {
  const bool ok = !p.empty() && p.front() == '/' &&
                  p.find_first_not_of(
                      "abcdefghijklmnopqrstuvwxyz"
                      "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789/._-") == std::string::npos;
  if (!ok) throw UsageError("--remote-key '" + p + "': expected an absolute path of letters, digits and / . _ -");
}

// Runs ssh (no local shell) and returns what the remote `cat` printed; throws naming the target.
std::string fetch_over_ssh(const KeygenOptions& o) {
  const std::string remote = "cat " + o.remote_key + " 2>/dev/null || sudo -n cat " + o.remote_key;
  std::vector<std::string> args = {"ssh", "-o", "BatchMode=yes"};
  args.insert(args.end(), o.ssh_args.begin(), o.ssh_args.end());
  args.insert(args.end(), {o.from, remote});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::array<int, 2> fds{};
  if (::pipe(fds.data()) != 0) throw heave::Error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw heave::Error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execvp("ssh", argv.data());
    _exit(127);
  }
  ::close(fds[1]);
  std::string text;
  std::array<char, 256> buf{};
  ssize_t n = 0;
  while ((n = ::read(fds[0], buf.data(), buf.size())) > 0 && text.size() < kMaxKeyFileChars)
    text.append(buf.data(), static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fill(text.begin(), text.end(), '\0');
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw heave::Error("ssh " + o.from + " could not read " + o.remote_key + " (exit " + std::to_string(code) +
                       (code == 127 ? ": no ssh client? apt-get install openssh-client" : "") +
                       "); is the heave-rig package installed there, and may this login read it (root, or "
                       "password-less sudo)?");
  }
  return text;
}

void run_keygen(const KeygenOptions& o) {
  if (o.out.empty()) throw UsageError("give --out FILE: where to write the key (e.g. ~/.config/heave/rig.key)");
  if (!o.from.empty()) check_remote_path(o.remote_key);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(o.out, ec))
    throw UsageError("--out " + o.out + " exists: a key is never overwritten (remove it first to replace it)");
  const fs::path dir = fs::absolute(o.out).parent_path();
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw UsageError("--out " + o.out + ": cannot create " + dir.string() + ": " + ec.message());
    fs::permissions(dir, fs::perms::owner_all, ec);  // like ~/.config: the owner's only
  }
  std::optional<heave::auth::Key> key;
  if (o.from.empty()) {
    key = heave::auth::generate_key(static_cast<std::size_t>(o.bytes));
  } else {
    std::string text = fetch_over_ssh(o);
    try {
      key = heave::auth::parse_key_hex(text);
    } catch (const heave::auth::AuthError& e) {
      std::fill(text.begin(), text.end(), '\0');
      throw heave::Error(o.from + ":" + o.remote_key + ": " + e.what());
    }
    std::fill(text.begin(), text.end(), '\0');
  }
  heave::auth::write_key_file(o.out, *key);
  std::printf("heave keygen: wrote %s (mode 600), key %s%s\n", o.out.c_str(), key->fingerprint().c_str(),
              o.from.empty() ? "" : (" from " + o.from + ":" + o.remote_key).c_str());
  if (o.from.empty())
    std::printf(
        "heave keygen: give the rig the same key: install it as %s (mode 600, owner heave-rig), or fetch "
        "the rig's own with heave keygen --from TARGET (docs/hardening.md)\n",
        kRigKeyPath);
}

}  // namespace

void add_keygen_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<KeygenOptions>();
  CLI::App* cmd = app.add_subcommand("keygen", "Write the link's HMAC key: a fresh one, or the rig's over ssh");
  cmd->add_option("--out", opt->out, "key file to write (mode 600; never overwritten)");
  cmd->add_option("--from", opt->from, "fetch the rig's key over ssh from this target (e.g. root@rig1)");
  cmd->add_option("--remote-key", opt->remote_key, "the key's path on the rig")->capture_default_str();
  cmd->add_option("--ssh-arg", opt->ssh_args,
                  "an argument for ssh before the target (repeat: --ssh-arg=-p --ssh-arg=2222)");
  cmd->add_option("--bytes", opt->bytes, "length of a fresh key in bytes")
      ->check(CLI::Range(static_cast<int>(heave::auth::kMinKeyBytes), static_cast<int>(heave::auth::kMaxKeyBytes)))
      ->capture_default_str();
  cmd->callback([opt, &exit_code] {
    try {
      run_keygen(*opt);
    } catch (const heave::auth::AuthError& e) {
      throw UsageError(e.what());  // a key file in the way, or one that cannot be created
    }
    exit_code = 0;
  });
}

}  // namespace heave::cli
