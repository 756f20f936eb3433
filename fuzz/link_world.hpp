// A RigCore behind an LcmLink on LCM's in-process provider (memq://): the fuzz targets for
// HEAVE_POLICY and HEAVE_COMMAND feed raw payload bytes through LcmLink::receive_*, the very path
// the LCM handlers take, and check the rig's decision against an independent decode.
//
// A RigCore takes ~50 ms to build under ASan (its 8192-sample raw queue), so one rig per key mode
// lives for the whole fuzzing process. To keep inputs independent of each other, every decodable
// message is re-based before it is sent: seq = epoch + (seq mod 4096) with a fresh epoch per
// input, run_id = 7 or 8; order, gaps and replays within one input stay the fuzzer's choice.
#pragma once

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "heave/auth/auth.hpp"
#include "heave/command_t.hpp"
#include "heave/policy_t.hpp"
#include "heave/rig/io/lcm_link.hpp"
#include "heave/rig/rig_core.hpp"

#include "fuzz_common.hpp"

namespace heave::fuzz {

inline const heave::auth::Key& fuzz_key() {
  static const heave::auth::Key k = heave::auth::parse_key_hex(std::string(64, 'c'));
  return k;
}

struct Rig {
  heave::rig::RigConfig cfg;
  heave::rig::RigCore core{cfg};
  std::unique_ptr<heave::rig::io::LcmLink> link;
  heave::rig::FrameOutbox out;
  std::int64_t t_us = 1'000'000;  // the rig's clock only moves forward, across inputs too
  void tick() {                   // hands queued policies/commands to the control side (the queues never fill up)
    core.tick(t_us, out);
    t_us += 1000;
  }
  explicit Rig(bool keyed) {
    heave::rig::io::LcmLinkOptions o;
    o.url = "memq://";
    if (keyed) o.key = fuzz_key();
    link = std::make_unique<heave::rig::io::LcmLink>(core, o);
  }
};

// Input layout: byte 0 = mode (bit 0: the rig has a key; bit 1: the harness signs each decodable
// message like the real host would, so the replay guard and the core are reached under a key),
// then messages, each as a 2-byte length and that many payload bytes.
struct LinkWorld {
  bool keyed, host_signs;
  Rig& rig;
  std::int64_t epoch;

  explicit LinkWorld(std::uint8_t mode) : keyed(mode & 1), host_signs(mode & 2), rig(shared(keyed)) {
    static std::int64_t next_epoch = 1 << 20;
    epoch = next_epoch;
    next_epoch += 1 << 13;
  }
  static Rig& shared(bool keyed) {
    static Rig plain(false), with_key(true);
    return keyed ? with_key : plain;
  }

  // The bytes to send: re-based (and signed, when the mode says so) if they decode, else as given.
  template <class Msg>
  std::vector<std::uint8_t> prepare(const std::uint8_t* p, std::size_t n) const {
    std::vector<std::uint8_t> b(p, p + n);
    // lcm-gen's decode trusts array counts (a negative one throws length_error): check first, as
    // the link does.
    const heave::Rejection bad = std::is_same_v<Msg, heave::policy_t> ? heave::rig::io::check_policy_bytes(p, n, 4096)
                                                                      : heave::rig::io::check_command_bytes(p, n, 4096);
    Msg m;
    if (bad || m.decode(p, 0, static_cast<int>(n)) != static_cast<int>(n)) return b;
    m.seq = epoch + static_cast<std::int64_t>(static_cast<std::uint64_t>(m.seq) % 4096);
    m.run_id = 7 + (m.run_id & 1);
    if (host_signs) heave::auth::sign(m, fuzz_key());
    b.resize(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    return b;
  }
};

// Every decision the link returns has a reason exactly when it rejects.
inline void check_decision(const heave::rig::io::LinkDecision& d) { HEAVE_FUZZ_CHECK(d.accepted == d.reason.empty()); }

}  // namespace heave::fuzz
