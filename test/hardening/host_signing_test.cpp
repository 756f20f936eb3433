// `heave learn`'s side of signing: LcmRigPort with the rig's key signs every policy and command so
// the rig's LcmLink (same key, LCM's in-process memq://) accepts them; without the key or with
// another one the rig refuses them with the reason. The session config carries key_file (the
// path, never the key) through the run directory's config.toml.
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "heave/auth/auth.hpp"
#include "heave/common/waveform.hpp"
#include "heave/rig/io/lcm_link.hpp"
#include "heave/rig/rig_core.hpp"
#include "heave/session/config.hpp"
#include "heave/session/lcm_session.hpp"

namespace {

using C = heave::command_t;

heave::auth::Key key(char c) { return heave::auth::parse_key_hex(std::string(64, c)); }

struct RigAndHost {
  heave::rig::RigCore core{heave::rig::RigConfig{}};
  heave::rig::io::LcmLink link;
  heave::session::LcmRigPort port;
  RigAndHost(std::optional<heave::auth::Key> rig_key, std::optional<heave::auth::Key> host_key)
      : link(core, options(std::move(rig_key))), port(link.lcm(), heave::session::LinkConfig{}, std::move(host_key)) {}
  static heave::rig::io::LcmLinkOptions options(std::optional<heave::auth::Key> k) {
    heave::rig::io::LcmLinkOptions o;
    o.url = "memq://";
    o.key = std::move(k);
    return o;
  }
  void pump() {
    for (int i = 0; i < 3; ++i) link.service(0);
  }
  void send_center_and_policy() {
    C c{};
    c.utime = 1;
    c.run_id = 7;
    c.seq = 1000;
    c.command = C::HEARTBEAT;
    port.send_command(c);
    heave::policy_t p{};
    p.utime = 1;
    p.run_id = 7;
    p.seq = 1;
    p.period_s = 1.0;
    p.amplitude_m = 0.03;
    p.num_params = 5;
    const auto s = heave::Waveform::preset_params(heave::Preset::Sine);
    p.params.assign(s.begin(), s.end());
    port.send_policy(p);
    pump();
  }
};

TEST(HostSigning, TheRigAcceptsWhatTheHostSignsWithTheSameKey) {
  RigAndHost w(key('a'), key('a'));
  w.send_center_and_policy();
  const auto c = w.link.counters();
  EXPECT_EQ(c.commands_received, 1u);
  EXPECT_EQ(c.policies_received, 1u);
  EXPECT_EQ(c.unauthenticated, 0u) << w.link.last_rejection();
  EXPECT_EQ(c.commands_rejected + c.policies_rejected, 0u) << w.link.last_rejection();
}

TEST(HostSigning, AHostWithoutTheKeyIsRefused) {
  RigAndHost w(key('a'), std::nullopt);
  w.send_center_and_policy();
  EXPECT_EQ(w.link.counters().unauthenticated, 2u);
  EXPECT_NE(w.link.last_rejection().find("unsigned"), std::string::npos) << w.link.last_rejection();
}

TEST(HostSigning, AHostWithAnotherKeyIsRefused) {
  RigAndHost w(key('a'), key('b'));
  w.send_center_and_policy();
  EXPECT_EQ(w.link.counters().unauthenticated, 2u);
  EXPECT_NE(w.link.last_rejection().find("tag does not match"), std::string::npos) << w.link.last_rejection();
}

TEST(HostSigning, KeyFileTravelsInTheSessionConfigAsAPathOnly) {
  heave::session::LearnConfig cfg = heave::session::parse_config("[link]\nkey_file = \"/etc/heave/host.key\"\n", "t");
  EXPECT_EQ(cfg.link.key_file, "/etc/heave/host.key");
  const std::string toml = heave::session::to_toml(cfg);
  EXPECT_EQ(heave::session::parse_config(toml, "config.toml").link.key_file, "/etc/heave/host.key") << toml;
}

}  // namespace
