// libFuzzer target: every CAN frame decoder of common/can_frames (SYNC, heartbeat, EMCY, SocketCAN
// error frames) on arbitrary frames; the devices' PDOs and SDOs are fuzz_canopen_decoders'.
// Invariants: at most one decoder accepts a frame; an accepted data frame has exactly the
// protocol's standard id and DLC and re-encodes to the very same bytes (nothing dropped or
// invented); an error frame is accepted only with CAN_ERR_FLAG and never as data; decoders never
// read beyond the DLC's bytes into the rig's decision (ASan/UBSan watch the rest).
#include <linux/can.h>
#include <linux/can/error.h>

#include "heave/common/can_frames.hpp"

#include "fuzz_common.hpp"

namespace {

using namespace heave::can;

bool same(const can_frame& a, const can_frame& b) {
  if (a.can_id != b.can_id || a.can_dlc != b.can_dlc || a.can_dlc > CAN_MAX_DLEN) return false;
  return std::memcmp(a.data, b.data, a.can_dlc) == 0;
}

bool plain_data(const can_frame& f) { return (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0; }

template <class Msg>
int check_round_trip(const can_frame& f, canid_t want_id, std::uint8_t want_dlc) {
  Msg m;
  if (!decode(f, m)) return 0;
  HEAVE_FUZZ_CHECK(plain_data(f));
  HEAVE_FUZZ_CHECK((f.can_id & CAN_SFF_MASK) == want_id);
  HEAVE_FUZZ_CHECK(f.can_dlc == want_dlc);
  HEAVE_FUZZ_CHECK(same(encode(m), f));
  return 1;
}

bool known(Node n) {
  return n == Node::LinearEncoder || n == Node::RotaryEncoder || n == Node::LoadCell || n == Node::Drive ||
         n == Node::Rig;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  heave::fuzz::Bytes in(data, size);
  can_frame f;
  std::memset(&f, 0, sizeof f);
  f.can_id = in.u32();
  f.can_dlc = in.u8();  // anything, also > 8: every decoder must refuse a DLC it does not expect
  for (auto& b : f.data) b = in.u8();

  int accepted = 0;
  accepted += check_round_trip<Sync>(f, kSyncId, 1);
  {
    Heartbeat h;
    if (decode(f, h)) {
      ++accepted;
      HEAVE_FUZZ_CHECK(plain_data(f) && f.can_dlc == 1 && known(h.node));
      HEAVE_FUZZ_CHECK(f.can_id == heartbeat_id(h.node));
      HEAVE_FUZZ_CHECK(same(encode(h), f));
    }
  }
  {
    Emergency e;
    if (decode(f, e)) {
      ++accepted;
      HEAVE_FUZZ_CHECK(plain_data(f) && f.can_dlc == 8 && known(e.node));
      HEAVE_FUZZ_CHECK(f.can_id == emcy_id(e.node));
      HEAVE_FUZZ_CHECK(same(encode(e), f));
    }
  }
  {
    ErrorFrame e;
    if (decode(f, e)) {
      ++accepted;
      HEAVE_FUZZ_CHECK((f.can_id & CAN_ERR_FLAG) != 0);
      HEAVE_FUZZ_CHECK(e.bus_off == ((f.can_id & CAN_ERR_BUSOFF) != 0));
      HEAVE_FUZZ_CHECK(e.tx_timeout == ((f.can_id & CAN_ERR_TX_TIMEOUT) != 0));
      if ((f.can_id & CAN_ERR_CRTL) == 0) HEAVE_FUZZ_CHECK(!e.rx_overflow && !e.error_passive);
    }
  }
  HEAVE_FUZZ_CHECK(accepted <= 1);  // one frame, one meaning
  return 0;
}
