// The NMT master's boot sequence (docs/can.md, "Boot sequence").
#include "heave/rig/device_boot.hpp"

#include <cstring>

#include "heave/canopen/cia402.hpp"
#include "heave/canopen/cia404_406.hpp"
#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/rig/rig_core.hpp"

namespace heave::rig {

namespace co = heave::canopen;

namespace {
constexpr std::uint32_t kPdoInvalid = 0x80000000u;

}  // namespace

void DeviceBoot::add_pdo(Node& node, std::uint16_t comm, std::uint16_t map, canid_t cob, const co::PdoMap& m) noexcept {
  using S = Step;
  node.add(S{false, comm, co::cia301::kPdoCobIdSub, 4, kPdoInvalid | cob});
  if (m.count == 0) return;  // not used: left invalid
  node.add(S{false, map, 0, 1, 0});
  for (std::uint8_t i = 0; i < m.count; ++i)
    node.add(S{false, map, static_cast<std::uint8_t>(i + 1), 4, co::mapping_value(m.entries[i])});
  node.add(S{false, map, 0, 1, m.count});
  node.add(S{false, comm, co::cia301::kPdoTransmissionTypeSub, 1, co::cia301::kTransmissionSyncEvery});
  node.add(S{false, comm, co::cia301::kPdoCobIdSub, 4, cob});
}

DeviceBoot::DeviceBoot(const RigConfig& cfg) noexcept
    : retry_us_(static_cast<std::int64_t>(cfg.devices.boot_retry_s * 1e6)),
      timeout_us_(static_cast<std::int64_t>(cfg.devices.sdo_timeout_s * 1e6)) {
  const DevicesConfig& d = cfg.devices;
  build(nodes_[0], d.linear, false, d);
  build(nodes_[1], d.rotary, false, d);
  build(nodes_[2], d.loadcell, false, d);
  build(nodes_[3], d.drive, true, d);
}

void DeviceBoot::build(Node& n, const DeviceConfig& d, bool drive, const DevicesConfig& all) noexcept {
  n.id = static_cast<std::uint8_t>(d.node_id);
  n.sdo = co::SdoClient(n.id, timeout_us_);
  n.add(Step{true, 0x1000, 0, 4, d.device_type});
  n.add(Step{true, 0x1018, 1, 4, d.vendor_id});
  n.add(Step{true, 0x1018, 2, 4, d.product_code});
  if (d.resolution != 0) n.add(Step{true, co::cia406::kSingleTurnResolution.index, 0, 4, d.resolution});
  n.add(Step{false, 0x1017, 0, 2, static_cast<std::uint32_t>(d.heartbeat_ms)});
  for (int k = 0; k < 2; ++k)
    add_pdo(n, static_cast<std::uint16_t>(co::cia301::kTpdoCommunicationBase + k),
            static_cast<std::uint16_t>(co::cia301::kTpdoMappingBase + k), co::tpdo_id(k + 1, n.id), d.tpdo[k]);
  if (d.rpdo.count > 0)
    add_pdo(n, co::cia301::kRpdoCommunicationBase, co::cia301::kRpdoMappingBase, co::rpdo_id(1, n.id), d.rpdo);
  if (!drive) return;
  n.add(Step{false, co::cia402::kRatedTorque, 0, 4, static_cast<std::uint32_t>(all.rated_torque_mNm)});
  n.add(Step{false, 0x6075, 0, 4, static_cast<std::uint32_t>(all.rated_current_mA)});
  n.add(Step{false, co::cia402::kModesOfOperation, 0, 1, 10});
  n.add(Step{true, co::cia402::kModesOfOperationDisplay, 0, 1, 10});
}

void DeviceBoot::restart() noexcept {
  phase_ = Phase::Resetting;
  last_reset_us_ = 0;
  resets_sent_ = 0;
  failure_ = {};
  for (Node& n : nodes_) {
    n.next = 0;
    n.booted = n.pending = n.busy = false;
    n.sdo = co::SdoClient(n.id, timeout_us_);
  }
}

bool DeviceBoot::awaiting() const noexcept {
  if (phase_ == Phase::Resetting) {  // the boot-ups answer the reset
    if (resets_sent_ == 0) return false;
    for (const Node& n : nodes_)
      if (!n.booted) return true;
    return false;
  }
  if (phase_ != Phase::Configuring) return false;
  for (const Node& n : nodes_)
    if (n.busy && !n.pending && n.sdo.status() == heave::canopen::SdoStatus::Busy) return true;
  return false;
}

void DeviceBoot::on_frame(const can_frame& f, std::int64_t now_us) noexcept {
  if (phase_ == Phase::Resetting && resets_sent_ > 0) {
    if (const auto hb = co::parse_heartbeat(f); hb && hb->state == co::NmtState::BootUp)
      for (Node& n : nodes_)
        if (n.id == hb->node) n.booted = true;
    return;
  }
  if (phase_ != Phase::Configuring) return;
  for (Node& n : nodes_) {
    can_frame reply{};
    if (n.busy && n.sdo.on_frame(f, now_us, reply)) {
      n.pending_frame = reply;
      n.pending = true;
    }
  }
}

void DeviceBoot::fail(const Node& n, std::uint32_t abort, std::uint32_t read) noexcept {
  const Step& s = n.steps[n.next];
  failure_ = Failure{n.id, s.index, s.subindex, abort, read, s.value};
  phase_ = Phase::Failed;
}

// The node's current transfer: finished -> checked, then the next one started.
bool DeviceBoot::advance(Node& n, std::int64_t now_us, FrameOutbox& out) noexcept {
  if (n.pending) {
    out.push(n.pending_frame);
    n.pending = false;
  }
  can_frame f{};
  if (n.busy && n.sdo.poll(now_us, f)) out.push(f);  // timed out: the abort goes out
  if (n.busy) {
    const co::SdoStatus st = n.sdo.status();
    if (st == co::SdoStatus::Busy) return true;
    if (st == co::SdoStatus::Aborted) {
      fail(n, n.sdo.abort_code(), 0);
      return false;
    }
    const Step& s = n.steps[n.next];
    if (s.upload) {
      std::uint32_t v = 0;
      std::memcpy(&v, n.rx.data(), s.size);
      if (n.sdo.size() != s.size || v != s.value) {
        fail(n, 0, v);
        return false;
      }
    }
    n.busy = false;
    ++n.next;
  }
  if (n.next >= n.count) return true;
  const Step& s = n.steps[n.next];
  n.rx.fill(0);
  std::memcpy(n.tx.data(), &s.value, 4);
  const bool sent = s.upload ? n.sdo.upload(s.index, s.subindex, {n.rx.data(), s.size}, now_us, f)
                             : n.sdo.download(s.index, s.subindex, {n.tx.data(), s.size}, now_us, f);
  if (sent) {
    out.push(f);
    n.busy = true;
  }
  return true;
}

void DeviceBoot::step(std::int64_t now_us, FrameOutbox& out) noexcept {
  if (phase_ == Phase::Resetting) {
    bool all = resets_sent_ > 0;
    for (const Node& n : nodes_) all = all && n.booted;
    if (all) {
      phase_ = Phase::Configuring;
    } else if (resets_sent_ == 0 || now_us - last_reset_us_ >= retry_us_) {
      for (Node& n : nodes_) n.booted = false;
      out.push(co::make_nmt(co::NmtCommand::ResetCommunication, 0));
      last_reset_us_ = now_us;
      ++resets_sent_;
      return;
    } else {
      return;
    }
  }
  if (phase_ != Phase::Configuring) return;
  bool finished = true;
  for (Node& n : nodes_) {
    if (!advance(n, now_us, out)) return;
    finished = finished && n.next >= n.count && !n.busy;
  }
  if (!finished) return;
  for (const Node& n : nodes_) out.push(co::make_nmt(co::NmtCommand::Start, n.id));
  phase_ = Phase::Done;
}

}  // namespace heave::rig
