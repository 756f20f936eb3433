// The SDO client (CiA 301 §7.2.4.3): one transfer at a time to one server, requests on
// 0x600 + node, answers from 0x580 + node. Expedited up to four bytes, segmented above.
#include <algorithm>
#include <cstring>

#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/sdo.hpp"

namespace heave::canopen {

using namespace sdo_frame;

bool SdoClient::begin(std::uint16_t index, std::uint8_t subindex, std::int64_t now_us) noexcept {
  if (status_ == SdoStatus::Busy) return false;
  status_ = SdoStatus::Busy;
  index_ = index;
  subindex_ = subindex;
  done_ = expected_ = segments_ = 0;
  size_known_ = toggle_ = last_sent_ = by_server_ = false;
  abort_code_ = 0;
  return sent(now_us);
}

bool SdoClient::sent(std::int64_t now_us) noexcept {
  deadline_us_ = now_us + timeout_us_;
  return true;
}

bool SdoClient::fail(std::uint32_t code, can_frame& out) noexcept {
  status_ = SdoStatus::Aborted;
  phase_ = Phase::None;
  abort_code_ = code;
  out = make_abort(sdo_rx_id(node_), index_, subindex_, code);
  return true;
}

bool SdoClient::abort(std::uint32_t code, can_frame& out) noexcept {
  if (status_ != SdoStatus::Busy) return false;
  return fail(code, out);
}

bool SdoClient::upload(std::uint16_t index, std::uint8_t subindex, std::span<std::uint8_t> into, std::int64_t now_us,
                       can_frame& out) noexcept {
  if (!begin(index, subindex, now_us)) return false;
  rx_ = into;
  phase_ = Phase::InitUpload;
  out = make(sdo_rx_id(node_), kCcsInitUpload << 5, index, subindex);
  return true;
}

bool SdoClient::download(std::uint16_t index, std::uint8_t subindex, std::span<const std::uint8_t> data,
                         std::int64_t now_us, can_frame& out) noexcept {
  if (!begin(index, subindex, now_us)) return false;
  tx_ = data;
  expected_ = data.size();
  if (!data.empty() && data.size() <= kExpeditedBytes) {
    const auto n = static_cast<std::uint8_t>(kExpeditedBytes - data.size());
    out = make(sdo_rx_id(node_), static_cast<std::uint8_t>((kCcsInitDownload << 5) | (n << 2) | 0x03), index, subindex);
    std::memcpy(out.data + 4, data.data(), data.size());
  } else {
    out = make(sdo_rx_id(node_), (kCcsInitDownload << 5) | 0x01, index, subindex);  // segmented, size indicated
    const auto size = static_cast<std::uint32_t>(data.size());
    for (int i = 0; i < 4; ++i) out.data[4 + i] = static_cast<std::uint8_t>(size >> (8 * i));
  }
  phase_ = Phase::InitDownload;
  return true;
}

bool SdoClient::send_segment(can_frame& out) noexcept {
  const std::size_t n = std::min(kSegmentBytes, tx_.size() - done_);
  last_sent_ = done_ + n == tx_.size();
  out = can_frame{};
  out.can_id = sdo_rx_id(node_);
  out.can_dlc = kDlc;
  out.data[0] = static_cast<std::uint8_t>((kCcsDownloadSegment << 5) | (toggle_ ? 0x10 : 0) |
                                          ((kSegmentBytes - n) << 1) | (last_sent_ ? 0x01 : 0));
  std::memcpy(out.data + 1, tx_.data() + done_, n);
  done_ += n;
  ++segments_;
  return true;
}

bool SdoClient::on_frame(const can_frame& in, std::int64_t now_us, can_frame& out) noexcept {
  if (status_ != SdoStatus::Busy || in.can_id != sdo_tx_id(node_) || in.can_dlc != kDlc) return false;
  const std::uint8_t* d = in.data;
  const std::uint8_t cs = specifier(d[0]);
  if (cs == kAbort) {  // the server gave up: nothing to answer
    status_ = SdoStatus::Aborted;
    phase_ = Phase::None;
    by_server_ = true;
    abort_code_ = u32_at(d + 4);
    return false;
  }
  sent(now_us);
  switch (phase_) {
    case Phase::InitDownload:
      if (cs != kScsInitDownload) return fail(sdo_abort::kCommandSpecifier, out);
      if (index_of(d) != index_ || d[3] != subindex_) return fail(sdo_abort::kParameterIncompatible, out);
      if (tx_.size() <= kExpeditedBytes && !tx_.empty()) {
        done_ = tx_.size();
        status_ = SdoStatus::Done;
        phase_ = Phase::None;
        return false;
      }
      phase_ = Phase::DownloadSegment;
      return send_segment(out);
    case Phase::DownloadSegment:
      if (cs != kScsDownloadSegment) return fail(sdo_abort::kCommandSpecifier, out);
      if (((d[0] & 0x10) != 0) != toggle_) return fail(sdo_abort::kToggleBit, out);
      toggle_ = !toggle_;
      if (last_sent_) {
        status_ = SdoStatus::Done;
        phase_ = Phase::None;
        return false;
      }
      return send_segment(out);
    case Phase::InitUpload:
      if (cs != kScsInitUpload) return fail(sdo_abort::kCommandSpecifier, out);
      if (index_of(d) != index_ || d[3] != subindex_) return fail(sdo_abort::kParameterIncompatible, out);
      return on_upload_init(d, out);
    case Phase::UploadSegment:
      if (cs != kScsUploadSegment) return fail(sdo_abort::kCommandSpecifier, out);
      return on_upload_segment(d, out);
    case Phase::None:
      break;
  }
  return false;
}

bool SdoClient::on_upload_init(const std::uint8_t* d, can_frame& out) noexcept {
  const bool expedited = (d[0] & 0x02) != 0, indicated = (d[0] & 0x01) != 0;
  if (expedited) {
    const std::size_t n = indicated ? kExpeditedBytes - ((d[0] >> 2) & 0x03) : kExpeditedBytes;
    if (n > rx_.size()) return fail(sdo_abort::kOutOfMemory, out);
    std::memcpy(rx_.data(), d + 4, n);
    done_ = n;
    status_ = SdoStatus::Done;
    phase_ = Phase::None;
    return false;
  }
  size_known_ = indicated;
  expected_ = indicated ? u32_at(d + 4) : 0;
  if (size_known_ && expected_ > rx_.size()) return fail(sdo_abort::kOutOfMemory, out);
  phase_ = Phase::UploadSegment;
  out = make(sdo_rx_id(node_), kCcsUploadSegment << 5, 0, 0);
  return true;
}

bool SdoClient::on_upload_segment(const std::uint8_t* d, can_frame& out) noexcept {
  if (((d[0] & 0x10) != 0) != toggle_) return fail(sdo_abort::kToggleBit, out);
  const std::size_t n = kSegmentBytes - ((d[0] >> 1) & 0x07);
  const bool last = (d[0] & 0x01) != 0;
  if (done_ + n > rx_.size()) return fail(sdo_abort::kOutOfMemory, out);
  if (size_known_ && done_ + n > expected_) return fail(sdo_abort::kLengthTooHigh, out);
  std::memcpy(rx_.data() + done_, d + 1, n);
  done_ += n;
  ++segments_;
  toggle_ = !toggle_;
  if (last) {
    if (size_known_ && done_ != expected_) return fail(sdo_abort::kLengthMismatch, out);
    status_ = SdoStatus::Done;
    phase_ = Phase::None;
    return false;
  }
  out = make(sdo_rx_id(node_), static_cast<std::uint8_t>((kCcsUploadSegment << 5) | (toggle_ ? 0x10 : 0)), 0, 0);
  return true;
}

bool SdoClient::poll(std::int64_t now_us, can_frame& out) noexcept {
  if (status_ != SdoStatus::Busy || now_us <= deadline_us_) return false;
  return fail(sdo_abort::kTimeout, out);
}

}  // namespace heave::canopen
