// libFuzzer target: the CANopen SDO client and server (canopen/, CiA 301 SDO) fed arbitrary frames,
// transfers and time steps in any order. The input is a list of operations (first byte of each).
// Invariants: every frame either side sends is a standard 11-bit data frame of DLC 8 on its own
// channel (0x600 + node from the client, 0x580 + node from the server); every abort code either
// side emits is one CiA 301 names; the server never changes an object's size beyond its storage,
// nor a fixed-size object's size at all; the client never reports more bytes than its buffer; a
// transfer between the two with nothing lost or altered always ends, and a completed one moved the
// very bytes (a download lands in the object, an upload returns the object's bytes).
#include <array>
#include <cstring>
#include <span>

#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/sdo.hpp"

#include "fuzz_common.hpp"

namespace {

using namespace heave::canopen;
constexpr std::uint8_t kNode = 0x04;
constexpr int kMaxExchangeSteps = 64;  // 64-byte objects: at most 10 segments each way

struct World {
  std::uint32_t u32 = 0x01020304;
  std::uint16_t ro = 0xBEEF;
  std::array<std::uint8_t, 48> domain{};
  std::array<OdEntry, 3> table{od_entry(0x2000, 1, Access::ReadWrite, u32), od_entry(0x1001, 0, Access::ReadOnly, ro),
                               OdEntry{0x2100, 0, Access::ReadWrite, domain, 5, true}};
  ObjectDictionary od{table};
  SdoServer server{kNode, od, 1000};
  SdoClient client{kNode, 1000};
  std::array<std::uint8_t, 64> rx{};
  std::array<std::uint8_t, 64> tx{};
  std::size_t tx_len = 0;
  bool uploading = false;
  std::int64_t now_us = 0;
};

void check_sent(const can_frame& f, canid_t id) {
  HEAVE_FUZZ_CHECK(f.can_id == id && f.can_dlc == sdo_frame::kDlc);
  if (sdo_frame::specifier(f.data[0]) == sdo_frame::kAbort)
    HEAVE_FUZZ_CHECK(sdo_abort_text(sdo_frame::u32_at(f.data + 4)) != "unknown SDO abort code");
}

void check_world(const World& w) {
  for (const OdEntry& e : w.table) {
    HEAVE_FUZZ_CHECK(e.size <= e.storage.size());
    if (!e.variable_size) HEAVE_FUZZ_CHECK(e.size == e.storage.size());
  }
  HEAVE_FUZZ_CHECK(w.client.size() <= (w.uploading ? w.rx.size() : w.tx_len));
}

can_frame arbitrary_frame(heave::fuzz::Bytes& in, canid_t usual_id) {
  can_frame f{};
  const std::uint8_t how = in.u8();
  f.can_id = (how & 0x80) != 0 ? in.u32() : usual_id;  // mostly on the channel, sometimes anything
  f.can_dlc = (how & 0x40) != 0 ? in.u8() : sdo_frame::kDlc;
  for (auto& b : f.data) b = in.u8();
  return f;
}

// Runs the client against the server with nothing lost: it must end within the step budget.
void exchange(World& w, can_frame out) {
  for (int step = 0; step < kMaxExchangeSteps; ++step) {
    check_sent(out, sdo_rx_id(kNode));
    can_frame ans{};
    if (!w.server.on_frame(out, w.now_us, ans)) break;
    check_sent(ans, sdo_tx_id(kNode));
    if (!w.client.on_frame(ans, w.now_us, out)) break;
  }
  HEAVE_FUZZ_CHECK(w.client.status() != SdoStatus::Busy);
}

void start(World& w, heave::fuzz::Bytes& in, bool upload) {
  const std::uint8_t which = in.u8() % 4;  // the three objects and a missing one
  const std::uint16_t index = which == 3 ? in.u16() : w.table[which].index;
  const std::uint8_t sub = which == 3 ? in.u8() : w.table[which].subindex;
  can_frame out{};
  if (w.client.status() == SdoStatus::Busy) {
    HEAVE_FUZZ_CHECK(!w.client.upload(index, sub, w.rx, w.now_us, out));  // one transfer at a time
    HEAVE_FUZZ_CHECK(w.client.abort(sdo_abort::kGeneral, out));
    w.server.on_frame(out, w.now_us, out);
  }
  w.uploading = upload;
  if (upload) {
    const std::size_t cap = in.u8() % (w.rx.size() + 1);
    HEAVE_FUZZ_CHECK(w.client.upload(index, sub, std::span(w.rx).first(cap), w.now_us, out));
    exchange(w, out);
    const OdEntry* e = w.od.find(index, sub);
    if (w.client.status() == SdoStatus::Done) {
      HEAVE_FUZZ_CHECK(e != nullptr && w.client.size() == e->size);
      HEAVE_FUZZ_CHECK(std::memcmp(w.rx.data(), e->storage.data(), e->size) == 0);
    }
  } else {
    std::size_t got = 0;
    const std::uint8_t* p = in.take(in.u8() % (w.tx.size() + 1), got);
    std::memcpy(w.tx.data(), p, got);
    w.tx_len = got;
    HEAVE_FUZZ_CHECK(w.client.download(index, sub, std::span(w.tx).first(got), w.now_us, out));
    exchange(w, out);
    const OdEntry* e = w.od.find(index, sub);
    if (w.client.status() == SdoStatus::Done) {
      HEAVE_FUZZ_CHECK(e != nullptr && e->size == got);
      HEAVE_FUZZ_CHECK(std::memcmp(w.tx.data(), e->storage.data(), got) == 0);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  heave::fuzz::Bytes in(data, size);
  World w;
  for (int ops = 0; in.left() > 0 && ops < 256; ++ops) {
    can_frame out{};
    switch (in.u8() % 6) {
      case 0:
        start(w, in, true);
        break;
      case 1:
        start(w, in, false);
        break;
      case 2:  // an arbitrary request to the server; its answer goes to the client
        if (w.server.on_frame(arbitrary_frame(in, sdo_rx_id(kNode)), w.now_us, out)) {
          check_sent(out, sdo_tx_id(kNode));
          can_frame next{};
          if (w.client.on_frame(out, w.now_us, next)) check_sent(next, sdo_rx_id(kNode));
        }
        break;
      case 3:  // an arbitrary answer to the client
        if (w.client.on_frame(arbitrary_frame(in, sdo_tx_id(kNode)), w.now_us, out)) check_sent(out, sdo_rx_id(kNode));
        break;
      case 4:  // time passes
        w.now_us += in.u16();
        if (w.client.poll(w.now_us, out)) {
          check_sent(out, sdo_rx_id(kNode));
          HEAVE_FUZZ_CHECK(w.client.abort_code() == sdo_abort::kTimeout);
        }
        if (w.server.poll(w.now_us, out)) check_sent(out, sdo_tx_id(kNode));
        break;
      default: {  // a client request with arbitrary bytes to the server (the server's decoder)
        can_frame f{};
        f.can_id = sdo_rx_id(kNode);
        f.can_dlc = sdo_frame::kDlc;
        for (auto& b : f.data) b = in.u8();
        if (w.server.on_frame(f, w.now_us, out)) check_sent(out, sdo_tx_id(kNode));
        break;
      }
    }
    check_world(w);
  }
  return 0;
}
