// The SDO client against the SDO server over a frame queue, every frame kept and checked against
// CiA 301's layout byte by byte.
#include "heave/canopen/sdo.hpp"

#include <array>
#include <deque>
#include <functional>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "heave/canopen/cob_id.hpp"

namespace heave::canopen {
namespace {

constexpr std::uint8_t kNode = 0x05;

using Bytes = std::array<std::uint8_t, 8>;
Bytes bytes(const can_frame& f) {
  Bytes b{};
  for (int i = 0; i < 8; ++i) b[i] = f.data[i];
  return b;
}

// A device: a u32, a u8, a read-only u16 and a 64-byte domain.
struct Device {
  std::uint32_t u32 = 0x12345678;
  std::uint8_t u8 = 0x42;
  std::uint16_t ro = 0xBEEF;
  std::array<std::uint8_t, 64> domain{};
  std::array<OdEntry, 4> table{od_entry(0x2000, 1, Access::ReadWrite, u32), od_entry(0x2000, 2, Access::ReadWrite, u8),
                               od_entry(0x1001, 0, Access::ReadOnly, ro),
                               OdEntry{0x2100, 0, Access::ReadWrite, domain, 0, true}};
  ObjectDictionary od{table};
  SdoServer server{kNode, od};
};

// Runs the exchange: frames go client -> server -> client until nobody has anything to send.
struct Wire {
  Wire(SdoClient& c, SdoServer& s) : client(c), server(s) {}
  SdoClient& client;
  SdoServer& server;
  std::vector<can_frame> to_server, to_client;  // everything that crossed, in order
  std::int64_t now_us = 0;
  // Drops the server's answer number `drop_answer` (0-based) when >= 0; mutates one when set.
  int drop_answer = -1;
  std::function<void(int, can_frame&)> tamper;

  void run(can_frame first) {
    std::deque<can_frame> q{first};
    int answers = 0;
    while (!q.empty()) {
      const can_frame req = q.front();
      q.pop_front();
      to_server.push_back(req);
      can_frame ans{};
      if (!server.on_frame(req, now_us, ans)) continue;
      const int k = answers++;
      if (k == drop_answer) continue;
      if (tamper) tamper(k, ans);
      to_client.push_back(ans);
      can_frame next{};
      if (client.on_frame(ans, now_us, next)) q.push_back(next);
    }
  }
};

TEST(SdoAbort, TextsOfCia301) {
  EXPECT_EQ(sdo_abort_text(0x05030000), "Toggle bit not alternated");
  EXPECT_EQ(sdo_abort_text(0x05040000), "SDO protocol timed out");
  EXPECT_EQ(sdo_abort_text(0x06020000), "Object does not exist in the object dictionary");
  EXPECT_EQ(sdo_abort_text(0x06090011), "Sub-index does not exist");
  EXPECT_EQ(sdo_abort_text(0x06010002), "Attempt to write a read only object");
  EXPECT_EQ(sdo_abort_text(0x08000000), "General error");
  EXPECT_EQ(sdo_abort_text(0x12345678), "unknown SDO abort code");
}

TEST(Sdo, ExpeditedUploadFramesByteByByte) {
  Device d;
  SdoClient c(kNode);
  std::array<std::uint8_t, 4> into{};
  can_frame first{};
  ASSERT_TRUE(c.upload(0x2000, 1, into, 0, first));
  Wire w(c, d.server);
  w.run(first);
  ASSERT_EQ(c.status(), SdoStatus::Done);
  EXPECT_EQ(c.size(), 4u);
  EXPECT_EQ(into, (std::array<std::uint8_t, 4>{0x78, 0x56, 0x34, 0x12}));
  ASSERT_EQ(w.to_server.size(), 1u);
  ASSERT_EQ(w.to_client.size(), 1u);
  EXPECT_EQ(w.to_server[0].can_id, 0x605u);
  EXPECT_EQ(w.to_server[0].can_dlc, 8);
  EXPECT_EQ(bytes(w.to_server[0]), (Bytes{0x40, 0x00, 0x20, 0x01, 0, 0, 0, 0}));  // ccs 2
  EXPECT_EQ(w.to_client[0].can_id, 0x585u);
  EXPECT_EQ(bytes(w.to_client[0]), (Bytes{0x43, 0x00, 0x20, 0x01, 0x78, 0x56, 0x34, 0x12}));  // e=1 s=1 n=0

  std::array<std::uint8_t, 4> one{};
  ASSERT_TRUE(c.upload(0x2000, 2, one, 0, first));
  Wire w2(c, d.server);
  w2.run(first);
  EXPECT_EQ(c.size(), 1u);
  EXPECT_EQ(bytes(w2.to_client[0]), (Bytes{0x4F, 0x00, 0x20, 0x02, 0x42, 0, 0, 0}));  // n = 3
}

TEST(Sdo, ExpeditedDownloadFramesByteByByte) {
  Device d;
  SdoClient c(kNode);
  const std::array<std::uint8_t, 4> v{0xEF, 0xBE, 0xAD, 0xDE};
  can_frame first{};
  ASSERT_TRUE(c.download(0x2000, 1, v, 0, first));
  Wire w(c, d.server);
  w.run(first);
  ASSERT_EQ(c.status(), SdoStatus::Done);
  EXPECT_EQ(d.u32, 0xDEADBEEFu);
  EXPECT_EQ(bytes(w.to_server[0]), (Bytes{0x23, 0x00, 0x20, 0x01, 0xEF, 0xBE, 0xAD, 0xDE}));  // ccs 1, e s n=0
  EXPECT_EQ(bytes(w.to_client[0]), (Bytes{0x60, 0x00, 0x20, 0x01, 0, 0, 0, 0}));              // scs 3

  const std::array<std::uint8_t, 1> b{0x99};
  ASSERT_TRUE(c.download(0x2000, 2, b, 0, first));
  EXPECT_EQ(bytes(first), (Bytes{0x2F, 0x00, 0x20, 0x02, 0x99, 0, 0, 0}));  // n = 3
  Wire w2(c, d.server);
  w2.run(first);
  EXPECT_EQ(d.u8, 0x99);
}

TEST(Sdo, SegmentedDownloadAndUploadOfManySegments) {
  Device d;
  SdoClient c(kNode);
  std::vector<std::uint8_t> data(61);
  std::iota(data.begin(), data.end(), std::uint8_t{1});
  can_frame first{};
  ASSERT_TRUE(c.download(0x2100, 0, data, 0, first));
  Wire w(c, d.server);
  w.run(first);
  ASSERT_EQ(c.status(), SdoStatus::Done) << sdo_abort_text(c.abort_code());
  EXPECT_EQ(c.segments(), 9u);  // 8 x 7 + 5
  EXPECT_EQ(d.table[3].size, 61u);
  EXPECT_TRUE(std::equal(data.begin(), data.end(), d.domain.begin()));
  // Initiate: ccs 1, s = 1, size 61 in bytes 4..7.
  EXPECT_EQ(bytes(w.to_server[0]), (Bytes{0x21, 0x00, 0x21, 0x00, 61, 0, 0, 0}));
  ASSERT_EQ(w.to_server.size(), 10u);
  for (std::size_t k = 1; k < w.to_server.size(); ++k) {
    const std::uint8_t b0 = w.to_server[k].data[0];
    const bool last = k == w.to_server.size() - 1;
    EXPECT_EQ(b0 >> 5, 0) << "segment " << k;                             // ccs 0
    EXPECT_EQ((b0 >> 4) & 1, static_cast<int>((k - 1) % 2)) << "toggle";  // 0, 1, 0, ...
    EXPECT_EQ((b0 >> 1) & 7, last ? 2 : 0) << "bytes without data";
    EXPECT_EQ(b0 & 1, last ? 1 : 0) << "c bit";
    EXPECT_EQ(bytes(w.to_client[k]), (Bytes{static_cast<std::uint8_t>(0x20 | (((k - 1) % 2) << 4)), 0, 0, 0, 0, 0, 0,
                                            0}));  // scs 1 echoes the toggle
  }
  EXPECT_EQ(bytes(w.to_server[9]), (Bytes{0x05, 57, 58, 59, 60, 61, 0, 0}));  // 9th: t=0 n=2 c=1

  std::array<std::uint8_t, 64> back{};
  ASSERT_TRUE(c.upload(0x2100, 0, back, 0, first));
  Wire u(c, d.server);
  u.run(first);
  ASSERT_EQ(c.status(), SdoStatus::Done) << sdo_abort_text(c.abort_code());
  EXPECT_EQ(c.size(), 61u);
  EXPECT_TRUE(std::equal(data.begin(), data.end(), back.begin()));
  EXPECT_EQ(bytes(u.to_client[0]), (Bytes{0x41, 0x00, 0x21, 0x00, 61, 0, 0, 0}));  // scs 2, s = 1, e = 0
  EXPECT_EQ(bytes(u.to_server[1]), (Bytes{0x60, 0, 0, 0, 0, 0, 0, 0}));            // ccs 3, t = 0
  EXPECT_EQ(bytes(u.to_server[2]), (Bytes{0x70, 0, 0, 0, 0, 0, 0, 0}));            // t = 1
  EXPECT_EQ(bytes(u.to_client[1]), (Bytes{0x00, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(bytes(u.to_client.back()), (Bytes{0x05, 57, 58, 59, 60, 61, 0, 0}));  // t=0 (9th) n=2 c=1
}

TEST(Sdo, ServerAbortsForMissingObjectSubindexAndAccess) {
  Device d;
  SdoClient c(kNode);
  std::array<std::uint8_t, 4> into{};
  can_frame first{};
  struct Case {
    std::uint16_t index;
    std::uint8_t sub;
    bool write;
    std::uint32_t code;
  };
  for (const Case k :
       {Case{0x3000, 0, false, 0x06020000}, Case{0x2000, 9, false, 0x06090011}, Case{0x1001, 0, true, 0x06010002}}) {
    if (k.write) {
      const std::array<std::uint8_t, 2> v{1, 2};
      ASSERT_TRUE(c.download(k.index, k.sub, v, 0, first));
    } else {
      ASSERT_TRUE(c.upload(k.index, k.sub, into, 0, first));
    }
    Wire w(c, d.server);
    w.run(first);
    EXPECT_EQ(c.status(), SdoStatus::Aborted);
    EXPECT_TRUE(c.aborted_by_server());
    EXPECT_EQ(c.abort_code(), k.code) << sdo_abort_text(c.abort_code());
    const std::uint8_t* a = w.to_client.back().data;
    EXPECT_EQ(a[0], 0x80);
    EXPECT_EQ(a[1] | (a[2] << 8), k.index);
    EXPECT_EQ(a[3], k.sub);
  }
  const std::array<std::uint8_t, 2> two{1, 2};  // 2 bytes into a u32
  ASSERT_TRUE(c.download(0x2000, 1, two, 0, first));
  Wire w(c, d.server);
  w.run(first);
  EXPECT_EQ(c.abort_code(), sdo_abort::kLengthTooLow);
  EXPECT_EQ(d.u32, 0x12345678u);  // untouched
}

TEST(Sdo, ClientAbortsMidTransferAndTheServerForgetsIt) {
  Device d;
  SdoClient c(kNode);
  std::vector<std::uint8_t> data(30, 0xAB);
  can_frame f{}, ans{};
  ASSERT_TRUE(c.download(0x2100, 0, data, 0, f));
  ASSERT_TRUE(d.server.on_frame(f, 0, ans));
  ASSERT_TRUE(c.on_frame(ans, 0, f));  // first segment
  ASSERT_TRUE(d.server.on_frame(f, 0, ans));
  EXPECT_TRUE(d.server.busy());
  ASSERT_TRUE(c.abort(sdo_abort::kGeneral, f));
  EXPECT_EQ(c.status(), SdoStatus::Aborted);
  EXPECT_FALSE(c.aborted_by_server());
  EXPECT_EQ(f.can_id, 0x605u);
  EXPECT_EQ(bytes(f), (Bytes{0x80, 0x00, 0x21, 0x00, 0x00, 0x00, 0x00, 0x08}));  // 08000000h little-endian
  EXPECT_FALSE(d.server.on_frame(f, 0, ans));                                    // an abort is never answered
  EXPECT_FALSE(d.server.busy());
  EXPECT_FALSE(c.on_frame(ans, 0, f));  // a late answer after the abort is ignored
}

TEST(Sdo, ServerAbortMidSegmentedUpload) {
  Device d;
  d.table[3].size = 40;
  SdoClient c(kNode);
  std::array<std::uint8_t, 64> into{};
  can_frame first{};
  ASSERT_TRUE(c.upload(0x2100, 0, into, 0, first));
  Wire w(c, d.server);
  w.tamper = [](int k, can_frame& f) {
    if (k == 3) f = sdo_frame::make_abort(f.can_id, 0x2100, 0, 0x06060000);  // hardware error mid-way
  };
  w.run(first);
  EXPECT_EQ(c.status(), SdoStatus::Aborted);
  EXPECT_TRUE(c.aborted_by_server());
  EXPECT_EQ(c.abort_code(), 0x06060000u);
  EXPECT_EQ(sdo_abort_text(c.abort_code()), "Access failed due to a hardware error");
  EXPECT_EQ(c.size(), 14u);  // two segments arrived before it
}

TEST(Sdo, TimeoutOnBothSides) {
  Device d;
  SdoClient c(kNode, 50'000);
  std::vector<std::uint8_t> data(20, 1);
  can_frame f{}, ans{};
  ASSERT_TRUE(c.download(0x2100, 0, data, 1'000, f));
  ASSERT_TRUE(d.server.on_frame(f, 1'000, ans));  // initiate answered, then the answer is lost
  EXPECT_FALSE(c.poll(51'000, f));                // exactly the timeout: not yet
  ASSERT_TRUE(c.poll(51'001, f));
  EXPECT_EQ(c.status(), SdoStatus::Aborted);
  EXPECT_EQ(c.abort_code(), sdo_abort::kTimeout);
  EXPECT_EQ(bytes(f), (Bytes{0x80, 0x00, 0x21, 0x00, 0x00, 0x00, 0x04, 0x05}));
  // The server, left mid-transfer, times out on its own (default 100 ms).
  EXPECT_TRUE(d.server.busy());
  EXPECT_FALSE(d.server.poll(101'000, ans));
  ASSERT_TRUE(d.server.poll(101'001, ans));
  EXPECT_EQ(ans.can_id, 0x585u);
  EXPECT_EQ(d.server.last_abort(), sdo_abort::kTimeout);
  EXPECT_FALSE(d.server.busy());
}

TEST(Sdo, ToggleErrorIsAbortedByEitherSide) {
  Device d;
  SdoClient c(kNode);
  std::vector<std::uint8_t> data(30, 7);
  can_frame first{};
  // The server's second segment answer comes back with the wrong toggle: the client aborts.
  ASSERT_TRUE(c.download(0x2100, 0, data, 0, first));
  Wire w(c, d.server);
  w.tamper = [](int k, can_frame& f) {
    if (k == 2) f.data[0] ^= 0x10;
  };
  w.run(first);
  EXPECT_EQ(c.status(), SdoStatus::Aborted);
  EXPECT_FALSE(c.aborted_by_server());
  EXPECT_EQ(c.abort_code(), sdo_abort::kToggleBit);
  EXPECT_EQ(bytes(w.to_server.back()), (Bytes{0x80, 0x00, 0x21, 0x00, 0x00, 0x00, 0x03, 0x05}));
  EXPECT_FALSE(d.server.busy());  // it took the client's abort

  // A client segment with the wrong toggle: the server aborts.
  can_frame f{}, ans{};
  ASSERT_TRUE(c.download(0x2100, 0, data, 0, f));
  ASSERT_TRUE(d.server.on_frame(f, 0, ans));
  ASSERT_TRUE(c.on_frame(ans, 0, f));
  f.data[0] ^= 0x10;  // first segment must have t = 0
  ASSERT_TRUE(d.server.on_frame(f, 0, ans));
  EXPECT_EQ(bytes(ans), (Bytes{0x80, 0x00, 0x21, 0x00, 0x00, 0x00, 0x03, 0x05}));
  EXPECT_FALSE(c.on_frame(ans, 0, f));
  EXPECT_EQ(c.abort_code(), sdo_abort::kToggleBit);
  EXPECT_TRUE(c.aborted_by_server());
}

TEST(Sdo, UploadLargerThanTheBufferIsAborted) {
  Device d;
  d.table[3].size = 40;
  SdoClient c(kNode);
  std::array<std::uint8_t, 16> small{};
  can_frame first{};
  ASSERT_TRUE(c.upload(0x2100, 0, small, 0, first));
  Wire w(c, d.server);
  w.run(first);
  EXPECT_EQ(c.status(), SdoStatus::Aborted);
  EXPECT_EQ(c.abort_code(), sdo_abort::kOutOfMemory);
  EXPECT_FALSE(d.server.busy());
}

TEST(Sdo, BusyClientRefusesASecondTransferAndIgnoresOtherNodes) {
  Device d;
  SdoClient c(kNode);
  std::array<std::uint8_t, 4> into{};
  can_frame f{};
  ASSERT_TRUE(c.upload(0x2000, 1, into, 0, f));
  EXPECT_FALSE(c.upload(0x2000, 2, into, 0, f));
  can_frame other = sdo_frame::make(sdo_tx_id(kNode + 1), 0x43, 0x2000, 1);
  EXPECT_FALSE(c.on_frame(other, 0, f));
  EXPECT_EQ(c.status(), SdoStatus::Busy);
  can_frame block = sdo_frame::make(sdo_rx_id(kNode), 0xC0, 0x2000, 1);  // block download: not implemented
  can_frame ans{};
  ASSERT_TRUE(d.server.on_frame(block, 0, ans));
  EXPECT_EQ(sdo_frame::u32_at(ans.data + 4), sdo_abort::kCommandSpecifier);
}

TEST(Sdo, DownloadHookSeesTheCompletedEntry) {
  Device d;
  struct Seen {
    int calls = 0;
    std::uint16_t index = 0;
  } seen;
  d.server.on_download(
      [](void* ctx, const OdEntry& e) noexcept -> std::uint32_t {
        auto* s = static_cast<Seen*>(ctx);
        ++s->calls;
        s->index = e.index;
        return 0;
      },
      &seen);
  SdoClient c(kNode);
  const std::array<std::uint8_t, 4> v{1, 2, 3, 4};
  can_frame first{};
  ASSERT_TRUE(c.download(0x2000, 1, v, 0, first));
  Wire w(c, d.server);
  w.run(first);
  EXPECT_EQ(seen.calls, 1);
  EXPECT_EQ(seen.index, 0x2000);
  EXPECT_EQ(d.od.get<std::uint32_t>(0x2000, 1), 0x04030201u);
}

TEST(Sdo, AHookThatRefusesAValueAbortsAndKeepsTheOldOne) {
  Device d;
  ASSERT_TRUE(d.od.set<std::uint32_t>(0x2000, 1, 0x11111111u));
  d.server.on_download([](void*, const OdEntry&) noexcept -> std::uint32_t { return sdo_abort::kValueRange; }, nullptr);
  SdoClient c(kNode);
  const std::array<std::uint8_t, 4> v{1, 2, 3, 4};
  can_frame first{};
  ASSERT_TRUE(c.download(0x2000, 1, v, 0, first));
  Wire w(c, d.server);
  w.run(first);
  EXPECT_EQ(c.status(), SdoStatus::Aborted);
  EXPECT_EQ(c.abort_code(), sdo_abort::kValueRange);
  EXPECT_EQ(d.od.get<std::uint32_t>(0x2000, 1), 0x11111111u);
}

}  // namespace
}  // namespace heave::canopen
