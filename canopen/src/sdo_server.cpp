// The SDO server (CiA 301 §7.2.4.3): expedited and segmented download and upload over an
// ObjectDictionary. Requests arrive on 0x600 + node, answers go out on 0x580 + node.
#include <algorithm>
#include <array>
#include <cstring>

#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/sdo.hpp"

namespace heave::canopen {

using namespace sdo_frame;

bool SdoServer::fail(std::uint16_t index, std::uint8_t subindex, std::uint32_t code, can_frame& out) noexcept {
  phase_ = Phase::None;
  entry_ = nullptr;
  last_abort_ = code;
  out = make_abort(sdo_tx_id(node_), index, subindex, code);
  return true;
}

bool SdoServer::on_frame(const can_frame& in, std::int64_t now_us, can_frame& out) noexcept {
  if (in.can_id != sdo_rx_id(node_) || in.can_dlc != kDlc) return false;
  const std::uint8_t* d = in.data;
  const std::uint8_t cs = specifier(d[0]);
  deadline_us_ = now_us + timeout_us_;
  switch (cs) {
    case kCcsInitDownload:
      return init_download(d, out);
    case kCcsInitUpload:
      return init_upload(d, out);
    case kCcsDownloadSegment:
      if (phase_ != Phase::Download) return fail(0, 0, sdo_abort::kCommandSpecifier, out);
      return download_segment(d, out);
    case kCcsUploadSegment:
      if (phase_ != Phase::Upload) return fail(0, 0, sdo_abort::kCommandSpecifier, out);
      return upload_segment(d, out);
    case kAbort:  // the client gave up: no answer (CiA 301: an abort is never confirmed)
      phase_ = Phase::None;
      entry_ = nullptr;
      return false;
    default:  // block transfer (5, 6) and 7: not implemented
      return fail(index_of(d), d[3], sdo_abort::kCommandSpecifier, out);
  }
}

bool SdoServer::poll(std::int64_t now_us, can_frame& out) noexcept {
  if (phase_ == Phase::None || now_us <= deadline_us_) return false;
  return fail(entry_->index, entry_->subindex, sdo_abort::kTimeout, out);
}

std::uint32_t SdoServer::check_write_size(const OdEntry& e, std::size_t n) const noexcept {
  if (e.variable_size) return n > e.storage.size() ? sdo_abort::kLengthTooHigh : 0;
  if (n > e.size) return sdo_abort::kLengthTooHigh;
  if (n < e.size) return sdo_abort::kLengthTooLow;
  return 0;
}

bool SdoServer::init_download(const std::uint8_t* d, can_frame& out) noexcept {
  const std::uint16_t index = index_of(d);
  const std::uint8_t sub = d[3];
  OdEntry* e = od_.find(index, sub);
  if (e == nullptr) return fail(index, sub, od_.has_index(index) ? sdo_abort::kNoSubindex : sdo_abort::kNoObject, out);
  if (!e->writable()) return fail(index, sub, sdo_abort::kReadOnly, out);
  const bool expedited = (d[0] & 0x02) != 0, indicated = (d[0] & 0x01) != 0;
  if (expedited) {
    // Without the size indicated the value fills as much of the four bytes as the object is long.
    const std::size_t n = indicated ? kExpeditedBytes - ((d[0] >> 2) & 0x03)
                                    : std::min(kExpeditedBytes, e->variable_size ? kExpeditedBytes : e->size);
    if (const std::uint32_t code = check_write_size(*e, n); code != 0) return fail(index, sub, code, out);
    std::array<std::uint8_t, kExpeditedBytes> old{};
    const std::size_t old_size = e->size;
    std::memcpy(old.data(), e->storage.data(), std::min(old.size(), e->storage.size()));
    std::memcpy(e->storage.data(), d + 4, n);
    e->size = n;
    phase_ = Phase::None;
    if (const std::uint32_t code = hook_ != nullptr ? hook_(hook_context_, *e) : 0; code != 0) {
      std::memcpy(e->storage.data(), old.data(), std::min(old.size(), e->storage.size()));
      e->size = old_size;
      return fail(index, sub, code, out);
    }
  } else {
    size_known_ = indicated;
    expected_ = indicated ? u32_at(d + 4) : 0;
    if (indicated)
      if (const std::uint32_t code = check_write_size(*e, expected_); code != 0) return fail(index, sub, code, out);
    phase_ = Phase::Download;
    entry_ = e;
    offset_ = 0;
    toggle_ = false;
  }
  last_abort_ = 0;
  out = make(sdo_tx_id(node_), kScsInitDownload << 5, index, sub);
  return true;
}

bool SdoServer::download_segment(const std::uint8_t* d, can_frame& out) noexcept {
  OdEntry& e = *entry_;
  const bool toggle = (d[0] & 0x10) != 0, last = (d[0] & 0x01) != 0;
  if (toggle != toggle_) return fail(e.index, e.subindex, sdo_abort::kToggleBit, out);
  const std::size_t n = kSegmentBytes - ((d[0] >> 1) & 0x07);
  if (offset_ + n > e.storage.size() || (size_known_ && offset_ + n > expected_))
    return fail(e.index, e.subindex, sdo_abort::kLengthTooHigh, out);
  std::memcpy(e.storage.data() + offset_, d + 1, n);
  offset_ += n;
  out = make(sdo_tx_id(node_), static_cast<std::uint8_t>((kScsDownloadSegment << 5) | (toggle ? 0x10 : 0)), 0, 0);
  toggle_ = !toggle_;
  if (!last) return true;
  if (size_known_ && offset_ != expected_) return fail(e.index, e.subindex, sdo_abort::kLengthMismatch, out);
  if (!e.variable_size && offset_ != e.size)
    return fail(e.index, e.subindex, offset_ > e.size ? sdo_abort::kLengthTooHigh : sdo_abort::kLengthTooLow, out);
  e.size = offset_;
  phase_ = Phase::None;
  entry_ = nullptr;
  if (const std::uint32_t code = hook_ != nullptr ? hook_(hook_context_, e) : 0; code != 0)
    return fail(e.index, e.subindex, code, out);
  return true;
}

bool SdoServer::init_upload(const std::uint8_t* d, can_frame& out) noexcept {
  const std::uint16_t index = index_of(d);
  const std::uint8_t sub = d[3];
  OdEntry* e = od_.find(index, sub);
  if (e == nullptr) return fail(index, sub, od_.has_index(index) ? sdo_abort::kNoSubindex : sdo_abort::kNoObject, out);
  if (!e->readable()) return fail(index, sub, sdo_abort::kWriteOnly, out);
  last_abort_ = 0;
  if (e->size >= 1 && e->size <= kExpeditedBytes) {
    const auto n = static_cast<std::uint8_t>(kExpeditedBytes - e->size);
    out = make(sdo_tx_id(node_), static_cast<std::uint8_t>((kScsInitUpload << 5) | (n << 2) | 0x03), index, sub);
    std::memcpy(out.data + 4, e->storage.data(), e->size);
    phase_ = Phase::None;
    return true;
  }
  out = make(sdo_tx_id(node_), (kScsInitUpload << 5) | 0x01, index, sub);  // segmented, size indicated
  const auto size = static_cast<std::uint32_t>(e->size);
  for (int i = 0; i < 4; ++i) out.data[4 + i] = static_cast<std::uint8_t>(size >> (8 * i));
  phase_ = Phase::Upload;
  entry_ = e;
  offset_ = 0;
  toggle_ = false;
  return true;
}

bool SdoServer::upload_segment(const std::uint8_t* d, can_frame& out) noexcept {
  const OdEntry& e = *entry_;
  const bool toggle = (d[0] & 0x10) != 0;
  if (toggle != toggle_) return fail(e.index, e.subindex, sdo_abort::kToggleBit, out);
  const std::size_t n = std::min(kSegmentBytes, e.size - offset_);
  const bool last = offset_ + n == e.size;
  const auto byte0 = static_cast<std::uint8_t>((kScsUploadSegment << 5) | (toggle ? 0x10 : 0) |
                                               ((kSegmentBytes - n) << 1) | (last ? 0x01 : 0));
  out = can_frame{};
  out.can_id = sdo_tx_id(node_);
  out.can_dlc = kDlc;
  out.data[0] = byte0;
  std::memcpy(out.data + 1, e.storage.data() + offset_, n);
  offset_ += n;
  toggle_ = !toggle_;
  if (last) {
    phase_ = Phase::None;
    entry_ = nullptr;
  }
  return true;
}

}  // namespace heave::canopen
