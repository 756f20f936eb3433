// CiA 301 SDO (service data objects): the abort codes with their text, an SDO client (expedited and
// segmented upload and download, toggle bit, timeout, abort) and an SDO server over an
// ObjectDictionary, both as small state machines fed frames and the time (docs/can.md, "CANopen
// library"). Block transfer is not implemented: the server answers it with abort 05040001h.
// Every call is noexcept, allocates nothing and reads no clock; a call that returns true has
// written a frame to `out` that the caller must send.
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "heave/canopen/object_dictionary.hpp"

namespace heave::canopen {

// The abort codes of CiA 301 (table "SDO abort codes") the client and server use.
namespace sdo_abort {
constexpr std::uint32_t kToggleBit = 0x05030000;
constexpr std::uint32_t kTimeout = 0x05040000;
constexpr std::uint32_t kCommandSpecifier = 0x05040001;
constexpr std::uint32_t kOutOfMemory = 0x05040005;
constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
constexpr std::uint32_t kWriteOnly = 0x06010001;
constexpr std::uint32_t kReadOnly = 0x06010002;
constexpr std::uint32_t kNoObject = 0x06020000;
constexpr std::uint32_t kNotMappable = 0x06040041;
constexpr std::uint32_t kPdoLengthExceeded = 0x06040042;
constexpr std::uint32_t kParameterIncompatible = 0x06040043;
constexpr std::uint32_t kValueRange = 0x06090030;
constexpr std::uint32_t kDeviceState = 0x08000022;
constexpr std::uint32_t kLengthMismatch = 0x06070010;
constexpr std::uint32_t kLengthTooHigh = 0x06070012;
constexpr std::uint32_t kLengthTooLow = 0x06070013;
constexpr std::uint32_t kNoSubindex = 0x06090011;
constexpr std::uint32_t kGeneral = 0x08000000;
}  // namespace sdo_abort

// CiA 301's text of an abort code; "unknown SDO abort code" for one the standard does not define.
std::string_view sdo_abort_text(std::uint32_t code) noexcept;

constexpr std::int64_t kDefaultSdoTimeout_us = 100'000;  // per request/response, like most masters

enum class SdoStatus : std::uint8_t { Idle, Busy, Done, Aborted };

class SdoClient {
 public:
  explicit SdoClient(std::uint8_t server_node, std::int64_t timeout_us = kDefaultSdoTimeout_us) noexcept
      : node_(server_node), timeout_us_(timeout_us) {}

  // Starts reading (index, subindex) into `into`; false (nothing to send) while a transfer runs.
  bool upload(std::uint16_t index, std::uint8_t subindex, std::span<std::uint8_t> into, std::int64_t now_us,
              can_frame& out) noexcept;
  // Starts writing `data` (the caller keeps it alive until Done/Aborted): expedited up to 4 bytes,
  // segmented above. false while a transfer runs.
  bool download(std::uint16_t index, std::uint8_t subindex, std::span<const std::uint8_t> data, std::int64_t now_us,
                can_frame& out) noexcept;
  // A frame off the bus; frames not from this client's server are ignored.
  bool on_frame(const can_frame& in, std::int64_t now_us, can_frame& out) noexcept;
  // Aborts with 05040000h once the server has been silent for the timeout.
  bool poll(std::int64_t now_us, can_frame& out) noexcept;
  // Aborts the running transfer with `code` (false when none runs).
  bool abort(std::uint32_t code, can_frame& out) noexcept;

  SdoStatus status() const noexcept { return status_; }
  std::uint32_t abort_code() const noexcept { return abort_code_; }
  bool aborted_by_server() const noexcept { return by_server_; }
  std::size_t size() const noexcept { return done_; }  // bytes moved so far (upload: received)
  std::size_t segments() const noexcept { return segments_; }

 private:
  enum class Phase : std::uint8_t { None, InitDownload, DownloadSegment, InitUpload, UploadSegment };
  bool begin(std::uint16_t index, std::uint8_t subindex, std::int64_t now_us) noexcept;
  bool send_segment(can_frame& out) noexcept;
  bool on_upload_init(const std::uint8_t* d, can_frame& out) noexcept;
  bool on_upload_segment(const std::uint8_t* d, can_frame& out) noexcept;
  bool fail(std::uint32_t code, can_frame& out) noexcept;  // sends an abort
  bool sent(std::int64_t now_us) noexcept;

  std::uint8_t node_;
  std::int64_t timeout_us_;
  SdoStatus status_ = SdoStatus::Idle;
  Phase phase_ = Phase::None;
  std::uint16_t index_ = 0;
  std::uint8_t subindex_ = 0;
  std::span<std::uint8_t> rx_;
  std::span<const std::uint8_t> tx_;
  std::size_t done_ = 0, expected_ = 0, segments_ = 0;
  bool size_known_ = false, toggle_ = false, last_sent_ = false, by_server_ = false;
  std::uint32_t abort_code_ = 0;
  std::int64_t deadline_us_ = 0;
};

class SdoServer {
 public:
  // Called after a download completed into `entry` (e.g. an emulated device applying a setting).
  // It returns 0 to accept the value or an abort code to refuse it: the server then answers with
  // that abort and, for an expedited download, puts the entry's old bytes back (a hook refusing a
  // segmented download restores the value itself).
  using DownloadHook = std::uint32_t (*)(void* context, const OdEntry& entry) noexcept;

  SdoServer(std::uint8_t node, ObjectDictionary& od, std::int64_t timeout_us = kDefaultSdoTimeout_us) noexcept
      : node_(node), od_(od), timeout_us_(timeout_us) {}
  void on_download(DownloadHook hook, void* context) noexcept {
    hook_ = hook;
    hook_context_ = context;
  }

  // A frame off the bus; requests not addressed to this server are ignored.
  bool on_frame(const can_frame& in, std::int64_t now_us, can_frame& out) noexcept;
  // Aborts a segmented transfer the client left for longer than the timeout.
  bool poll(std::int64_t now_us, can_frame& out) noexcept;

  bool busy() const noexcept { return phase_ != Phase::None; }
  std::uint32_t last_abort() const noexcept { return last_abort_; }

 private:
  enum class Phase : std::uint8_t { None, Download, Upload };
  bool init_download(const std::uint8_t* d, can_frame& out) noexcept;
  bool download_segment(const std::uint8_t* d, can_frame& out) noexcept;
  bool init_upload(const std::uint8_t* d, can_frame& out) noexcept;
  bool upload_segment(const std::uint8_t* d, can_frame& out) noexcept;
  bool fail(std::uint16_t index, std::uint8_t subindex, std::uint32_t code, can_frame& out) noexcept;
  std::uint32_t check_write_size(const OdEntry& e, std::size_t n) const noexcept;

  std::uint8_t node_;
  ObjectDictionary& od_;
  std::int64_t timeout_us_;
  DownloadHook hook_ = nullptr;
  void* hook_context_ = nullptr;
  Phase phase_ = Phase::None;
  OdEntry* entry_ = nullptr;
  std::size_t offset_ = 0, expected_ = 0;
  bool size_known_ = false, toggle_ = false;
  std::uint32_t last_abort_ = 0;
  std::int64_t deadline_us_ = 0;
};

// The SDO frame layout of CiA 301 (shared by client, server and tests).
namespace sdo_frame {
constexpr std::uint8_t kCcsDownloadSegment = 0, kCcsInitDownload = 1, kCcsInitUpload = 2, kCcsUploadSegment = 3;
constexpr std::uint8_t kScsUploadSegment = 0, kScsDownloadSegment = 1, kScsInitUpload = 2, kScsInitDownload = 3;
constexpr std::uint8_t kAbort = 4;  // the same specifier both ways
constexpr std::uint8_t kDlc = 8;    // every SDO frame carries eight bytes
constexpr std::size_t kSegmentBytes = 7;
constexpr std::size_t kExpeditedBytes = 4;
constexpr std::uint8_t specifier(std::uint8_t byte0) { return static_cast<std::uint8_t>(byte0 >> 5); }
can_frame make(canid_t id, std::uint8_t byte0, std::uint16_t index, std::uint8_t subindex) noexcept;
can_frame make_abort(canid_t id, std::uint16_t index, std::uint8_t subindex, std::uint32_t code) noexcept;
std::uint16_t index_of(const std::uint8_t* d) noexcept;
std::uint32_t u32_at(const std::uint8_t* d) noexcept;  // bytes d[0..4), little-endian
}  // namespace sdo_frame

}  // namespace heave::canopen
