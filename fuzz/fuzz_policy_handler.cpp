// libFuzzer target: HEAVE_POLICY from raw LCM payload bytes to the rig's decision (LcmLink decode,
// tag check, replay guard, RigCore admission). Invariants: a rejection always has a reason; an
// accepted policy decodes to exactly the bytes received, has only finite numbers, passes
// Waveform::validate against the rig's limits, carries a valid tag when the rig has a key, and its
// seq is above every policy accepted before in the same run.
#include <map>

#include "heave/common/waveform.hpp"

#include "link_world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace heave;
  fuzz::Bytes in(data, size);
  fuzz::LinkWorld w(in.u8());
  std::map<std::int64_t, std::int64_t> last_seq_of_run;
  std::uint64_t sent = 0;
  const auto before = w.rig.link->counters();
  while (in.left() > 0) {
    std::size_t n = 0;
    const std::uint8_t* p = in.take(in.u16() % 1024, n);
    const std::vector<std::uint8_t> bytes = w.prepare<heave::policy_t>(p, n);
    const rig::io::LinkDecision d = w.rig.link->receive_policy(bytes.data(), bytes.size());
    ++sent;
    fuzz::check_decision(d);
    if (!d.accepted) continue;
    w.rig.tick();
    heave::policy_t m;
    HEAVE_FUZZ_CHECK(m.decode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
    HEAVE_FUZZ_CHECK(m.num_params == 5 && m.params.size() == 5);
    HEAVE_FUZZ_CHECK(std::isfinite(m.period_s) && std::isfinite(m.amplitude_m));
    Waveform::Params params{};
    for (std::size_t i = 0; i < params.size(); ++i) {
      HEAVE_FUZZ_CHECK(std::isfinite(m.params[i]));
      params[i] = m.params[i];
    }
    const Waveform wave(params, m.period_s, m.amplitude_m);
    HEAVE_FUZZ_CHECK(wave.well_formed() && wave.validate(w.rig.cfg.limits).empty());
    if (w.keyed) HEAVE_FUZZ_CHECK(!auth::check_tag(m, fuzz::fuzz_key()));
    const auto it = last_seq_of_run.find(m.run_id);
    if (it != last_seq_of_run.end()) HEAVE_FUZZ_CHECK(m.seq > it->second);
    last_seq_of_run[m.run_id] = m.seq;
  }
  const auto c = w.rig.link->counters();
  HEAVE_FUZZ_CHECK(c.policies_received - before.policies_received == sent);
  HEAVE_FUZZ_CHECK(c.policies_rejected - before.policies_rejected <= sent);
  if (!w.keyed) HEAVE_FUZZ_CHECK(c.unauthenticated == 0 && c.replayed == 0);
  return 0;
}
