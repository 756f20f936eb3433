// The link's key made and shared (docs/hardening.md, "Setting it up"): heave_auth's generate_key /
// write_key_file, and `heave keygen` writing a fresh key or fetching the rig's over ssh (a stand-in
// ssh on PATH plays the rig's side: what the command asks for and what comes back).
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "heave/auth/auth.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kRigKeyHex = "7a11c3" + std::string(58, 'b');  // 32 bytes: the rig's, in the stand-in

std::string run(const std::string& cmd, int& exit_code) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p != nullptr && std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  const int status = p == nullptr ? -1 : pclose(p);
  exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / (name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

unsigned mode_of(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? (st.st_mode & 0777u) : 0u;
}

TEST(KeyFile, AGeneratedKeyIsWrittenPrivateReadsBackAndIsNeverOverwritten) {
  const fs::path d = fresh_dir("keygen_lib");
  const heave::auth::Key a = heave::auth::generate_key();
  const heave::auth::Key b = heave::auth::generate_key();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_NE(a.fingerprint(), b.fingerprint()) << "two keys from the random source differ";
  EXPECT_THROW(heave::auth::generate_key(8), heave::auth::AuthError) << "shorter than the 16-byte minimum";
  heave::auth::write_key_file((d / "k").string(), a);
  EXPECT_EQ(mode_of(d / "k"), 0600u);
  EXPECT_EQ(heave::auth::load_key_file((d / "k").string()).fingerprint(), a.fingerprint());
  const std::string before = slurp(d / "k");
  EXPECT_EQ(before.size(), 65u) << "64 hex digits and a newline";
  try {
    heave::auth::write_key_file((d / "k").string(), b);
    ADD_FAILURE() << "an existing key file was overwritten";
  } catch (const heave::auth::AuthError& e) {
    EXPECT_NE(std::string(e.what()).find("never overwritten"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(d / "k"), before);
  fs::remove_all(d);
}

TEST(HeaveKeygen, WritesAFreshPrivateKeyNamingItsFingerprintOnly) {
  const fs::path d = fresh_dir("keygen_cli");
  const fs::path k = d / "sub" / "rig.key";  // the directory is made, like ~/.config/heave
  int code = -1;
  const std::string out = run(std::string(HEAVE_EXE) + " keygen --out " + k.string(), code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(mode_of(k), 0600u);
  const heave::auth::Key key = heave::auth::load_key_file(k.string());
  EXPECT_NE(out.find("key " + key.fingerprint()), std::string::npos) << out;
  EXPECT_EQ(out.find(slurp(k).substr(0, 16)), std::string::npos) << "key bytes printed\n" << out;
  const std::string again = run(std::string(HEAVE_EXE) + " keygen --out " + k.string(), code);
  EXPECT_EQ(code, 2) << again;
  EXPECT_NE(again.find("never overwritten"), std::string::npos) << again;
  EXPECT_EQ(heave::auth::load_key_file(k.string()).fingerprint(), key.fingerprint());
  const std::string no_out = run(std::string(HEAVE_EXE) + " keygen", code);
  EXPECT_EQ(code, 2) << no_out;
  EXPECT_NE(no_out.find("--out FILE"), std::string::npos) << no_out;
  fs::remove_all(d);
}

// A stand-in for ssh: logs its arguments, and prints the rig's key when asked for the package's path.
fs::path fake_ssh(const fs::path& dir, int exit_code) {
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  std::ofstream(bin / "ssh") << "#!/bin/sh\nprintf '%s\\n' \"$@\" > " << (dir / "ssh.args").string() << "\n"
                             << "case \"$*\" in *'cat /etc/heave/rig.key'*) echo " << kRigKeyHex << " ;; esac\n"
                             << "exit " << exit_code << "\n";
  ::chmod((bin / "ssh").c_str(), 0755);
  return bin;
}

TEST(HeaveKeygen, FetchesTheRigsKeyOverSshIntoAPrivateFile) {
  const fs::path d = fresh_dir("keygen_from");
  const fs::path bin = fake_ssh(d, 0);
  int code = -1;
  const std::string out = run("PATH=" + bin.string() + ":$PATH " + HEAVE_EXE + " keygen --from root@rig1 --out " +
                                  (d / "host.key").string() + " --ssh-arg=-p --ssh-arg=2222",
                              code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(mode_of(d / "host.key"), 0600u);
  const std::string fp = heave::auth::parse_key_hex(kRigKeyHex).fingerprint();
  EXPECT_EQ(heave::auth::load_key_file((d / "host.key").string()).fingerprint(), fp);
  EXPECT_NE(out.find("from root@rig1:/etc/heave/rig.key"), std::string::npos) << out;
  const std::string args = slurp(d / "ssh.args");
  EXPECT_NE(args.find("-p\n2222\nroot@rig1\n"), std::string::npos) << "ssh options before the target\n" << args;
  EXPECT_NE(args.find("BatchMode=yes"), std::string::npos) << "never a password prompt\n" << args;
  fs::remove_all(d);
}

TEST(HeaveKeygen, AnSshFailureOrAnswerThatIsNoKeyIsAnErrorAndWritesNothing) {
  const fs::path d = fresh_dir("keygen_fail");
  const fs::path bin = fake_ssh(d, 255);
  int code = -1;
  std::string out = run(
      "PATH=" + bin.string() + ":$PATH " + HEAVE_EXE + " keygen --from root@rig1 --out " + (d / "host.key").string(),
      code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("ssh root@rig1 could not read /etc/heave/rig.key"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "host.key"));
  fake_ssh(d, 0);  // answers, but a path it does not know: nothing printed
  out = run("PATH=" + bin.string() + ":$PATH " + HEAVE_EXE +
                " keygen --from root@rig1 --remote-key /etc/other.key --out " + (d / "host.key").string(),
            code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("root@rig1:/etc/other.key"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "host.key"));
  out = run(
      std::string(HEAVE_EXE) + " keygen --from root@rig1 --remote-key '/etc/x;rm' --out " + (d / "host.key").string(),
      code);
  EXPECT_EQ(code, 2) << "a remote path the remote shell would split is refused\n" << out;
  fs::remove_all(d);
}

}  // namespace
