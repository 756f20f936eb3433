// DeviceBoot: heave-rig as the CiA 301 NMT master bringing its four devices from power-on to
// Operational before the first control tick (docs/can.md, "Boot sequence"): NMT reset
// communication until every node has sent its boot-up, then per node over SDO the identity check
// (1000h, 1018h), the resolution check (6501h), the heartbeat producer time (1017h), the PDO
// mappings (each PDO made invalid, mapped, made valid), and for the drive its rated values and
// cyclic synchronous torque (6060h = 10, read back from 6061h); NMT start once every node passed.
// Fed frames and the time by RigCore's tick until done(); no allocation, no clock, no throw.
#pragma once

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "heave/canopen/pdo.hpp"
#include "heave/canopen/sdo.hpp"
#include "heave/rig/config.hpp"

namespace heave::rig {

struct FrameOutbox;

class DeviceBoot {
 public:
  enum class Phase : std::uint8_t { Resetting, Configuring, Done, Failed };
  struct Failure {
    std::uint8_t node = 0;
    std::uint16_t index = 0;
    std::uint8_t subindex = 0;
    std::uint32_t abort_code = 0;  // 0: the transfer worked but the value read was not the expected
    std::uint32_t read = 0, expected = 0;
  };
  static constexpr int kNodes = 4;
  static constexpr std::size_t kMaxSteps = 48;

  explicit DeviceBoot(const RigConfig& cfg) noexcept;
  void restart() noexcept;  // from NMT reset communication again
  void on_frame(const can_frame& f, std::int64_t now_us) noexcept;
  void step(std::int64_t now_us, FrameOutbox& out) noexcept;

  Phase phase() const noexcept { return phase_; }
  bool done() const noexcept { return phase_ == Phase::Done; }
  bool failed() const noexcept { return phase_ == Phase::Failed; }
  const Failure& failure() const noexcept { return failure_; }
  // A boot-up or an SDO answer is outstanding (a lockstep loop waits for it instead of a SYNC's PDOs).
  bool awaiting() const noexcept;
  std::int64_t resets_sent() const noexcept { return resets_sent_; }

 private:
  struct Step {
    bool upload = false;
    std::uint16_t index = 0;
    std::uint8_t subindex = 0;
    std::uint8_t size = 4;
    std::uint32_t value = 0;  // download: the value; upload: the expected value
  };
  struct Node {
    std::uint8_t id = 0;
    std::array<Step, kMaxSteps> steps{};
    std::size_t count = 0, next = 0;
    heave::canopen::SdoClient sdo{0};
    std::array<std::uint8_t, 4> rx{}, tx{};
    bool booted = false, pending = false, busy = false;
    can_frame pending_frame{};
    void add(const Step& s) noexcept {
      if (count < kMaxSteps) steps[count++] = s;
    }
  };
  void add_pdo(Node& n, std::uint16_t comm, std::uint16_t map, canid_t cob, const heave::canopen::PdoMap& m) noexcept;
  void build(Node& n, const DeviceConfig& d, bool drive, const DevicesConfig& all) noexcept;
  bool advance(Node& n, std::int64_t now_us, FrameOutbox& out) noexcept;  // false: failed
  void fail(const Node& n, std::uint32_t abort, std::uint32_t read) noexcept;

  std::array<Node, kNodes> nodes_{};
  std::int64_t retry_us_, timeout_us_;
  Phase phase_ = Phase::Resetting;
  std::int64_t last_reset_us_ = 0;
  std::int64_t resets_sent_ = 0;
  Failure failure_{};
};

}  // namespace heave::rig
