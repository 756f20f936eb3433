// A CANopen device (CiA 301 slave) for emulators and test mocks: the NMT state machine, the boot-up
// and heartbeat producer (1017h), an SDO server over an object dictionary that holds the
// communication objects (1000h, 1001h, 1017h, 1018h, two TPDOs 1800h/1A00h, one RPDO 1400h/1600h)
// and the caller's application objects, and the PDOs packed from and unpacked into those objects
// by whatever mapping a master wrote (docs/can.md, "Process data"). Synchronous PDOs only
// (transmission type 1..240 is treated as every SYNC). Mapping rules (CiA 301 §7.5.2.35): the
// mapping of a PDO changes only while the PDO is invalid and subindex 0 is 0, and only in
// pre-operational; a PDO made valid must map existing, readable, whole-byte objects within 64 bits.
// Nothing here allocates, locks or throws; the dictionary points into the object, so it is neither
// copied nor moved.
#pragma once

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "heave/canopen/nmt.hpp"
#include "heave/canopen/object_dictionary.hpp"
#include "heave/canopen/pdo.hpp"
#include "heave/canopen/sdo.hpp"

namespace heave::canopen {

struct Identity {
  std::uint32_t device_type = 0;  // 1000h: low 16 bits the profile (402, 404, 406)
  std::uint32_t vendor_id = 0;    // 1018h:01
  std::uint32_t product_code = 0;
  std::uint32_t revision = 0;
  std::uint32_t serial = 0;
};

// Frames a slave wants sent; the caller hands them to the bus.
struct SlaveOutbox {
  std::array<can_frame, 4> frames{};
  std::size_t count = 0;
  void push(const can_frame& f) noexcept {
    if (count < frames.size()) frames[count++] = f;
  }
};

class Slave {
 public:
  static constexpr int kTpdos = 2;
  static constexpr std::size_t kMaxEntries = 64;

  Slave(std::uint8_t node, const Identity& identity) noexcept;
  Slave(const Slave&) = delete;
  Slave& operator=(const Slave&) = delete;

  // An application object (storage the caller owns, alive as long as the slave). false when full.
  bool add(const OdEntry& entry) noexcept;
  // The mappings and COB-ids reset communication restores (and the power-on values).
  void set_default_tpdo(int n, const PdoMap& map, bool valid) noexcept;
  void set_default_rpdo(const PdoMap& map, bool valid) noexcept;
  void set_default_heartbeat_ms(std::uint16_t ms) noexcept { default_heartbeat_ms_ = ms; }
  // Checks downloads to the application objects (0: accept, else the abort code).
  void on_application_download(SdoServer::DownloadHook hook, void* context) noexcept {
    app_hook_ = hook;
    app_context_ = context;
  }

  // Power on: initialisation -> pre-operational with the boot-up heartbeat.
  void power_on(std::int64_t now_us, SlaveOutbox& out) noexcept;
  // NMT, SDO requests and the RPDO; anything else is ignored.
  void on_frame(const can_frame& f, std::int64_t now_us, SlaveOutbox& out) noexcept;
  // SYNC: the TPDOs (operational only), packed from the objects as they are now.
  void on_sync(SlaveOutbox& out) noexcept;
  // The heartbeat when its time has come (1017h > 0).
  void poll(std::int64_t now_us, SlaveOutbox& out) noexcept;

  // Fault hooks: every SDO request for (index, subindex) -- subindex 0xFF: any -- is aborted with
  // `code`; a slave told to stop its heartbeat keeps its PDOs (a node whose producer died).
  void refuse_sdo(std::uint16_t index, std::uint8_t subindex, std::uint32_t code) noexcept;
  void stop_heartbeat() noexcept { heartbeat_stopped_ = true; }

  NmtState state() const noexcept { return state_; }
  std::uint8_t node() const noexcept { return node_; }
  ObjectDictionary& od() noexcept { return od_; }
  const PdoMap& tpdo_map(int n) const noexcept { return tpdo_[n - 1].map; }
  std::uint32_t rpdo_count() const noexcept { return rpdos_received_; }
  unsigned communication_resets() const noexcept { return resets_; }
  std::uint16_t heartbeat_ms() const noexcept { return heartbeat_ms_; }

 private:
  struct Pdo {
    std::uint8_t highest_sub = 2;
    std::uint32_t cob_id = 0;
    std::uint8_t transmission = 1;
    std::uint8_t count = 0;
    std::array<std::uint32_t, kMaxPdoEntries> raw{};
    PdoMap map{};  // decoded from count/raw when the PDO is made valid
    PdoMap default_map{};
    bool default_valid = false;
    std::uint16_t comm_index = 0, map_index = 0;
    bool valid() const noexcept { return (cob_id & 0x80000000u) == 0; }
  };
  static std::uint32_t on_download(void* self, const OdEntry& e) noexcept;
  std::uint32_t check_download(const OdEntry& e) noexcept;
  std::uint32_t check_mapping(const Pdo& p, bool transmit) noexcept;
  void add_pdo_objects(Pdo& p) noexcept;
  void reset_communication(std::int64_t now_us, SlaveOutbox& out) noexcept;
  void restore(Pdo& p) noexcept;
  Pdo* pdo_of(std::uint16_t index) noexcept;
  void unpack_rpdo(const can_frame& f) noexcept;
  bool refused(const can_frame& f, SlaveOutbox& out) noexcept;

  std::uint8_t node_;
  Identity identity_;
  std::uint8_t identity_count_ = 4, error_register_ = 0;
  std::uint16_t heartbeat_ms_ = 0, default_heartbeat_ms_ = 0;
  std::array<Pdo, kTpdos> tpdo_{};
  Pdo rpdo_{};
  std::array<OdEntry, kMaxEntries> entries_{};
  std::size_t n_entries_ = 0;
  ObjectDictionary od_;
  SdoServer server_;
  NmtState state_ = NmtState::BootUp;
  std::int64_t next_heartbeat_us_ = 0;
  bool heartbeat_stopped_ = false, powered_ = false;
  std::uint32_t rpdos_received_ = 0;
  unsigned resets_ = 0;
  std::uint16_t refuse_index_ = 0;
  std::uint8_t refuse_sub_ = 0;
  std::uint32_t refuse_code_ = 0;
  SdoServer::DownloadHook app_hook_ = nullptr;
  void* app_context_ = nullptr;
};

}  // namespace heave::canopen
