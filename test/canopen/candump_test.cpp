#include "heave/canopen/candump.hpp"

#include <linux/can/error.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace heave::canopen {
namespace {

std::string line_of(const can_frame& f, std::int64_t t_us, const char* iface = "can0") {
  char buf[kCandumpLineMax];
  const std::size_t n = format_candump(f, t_us, iface, buf, sizeof buf);
  return {buf, n};
}

can_frame frame(canid_t id, std::initializer_list<std::uint8_t> data) {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = static_cast<std::uint8_t>(data.size());
  std::size_t i = 0;
  for (auto b : data) f.data[i++] = b;
  return f;
}

std::filesystem::path temp_file(const char* name) {
  return std::filesystem::temp_directory_path() / (std::string(name) + "-" + std::to_string(::getpid()) + ".log");
}

TEST(Candump, FormatsLikeCandumpDashL) {
  EXPECT_EQ(line_of(frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}), 1'700'000'000'123'456),
            "(1700000000.123456) can0 123#DEADBEEF\n");
  EXPECT_EQ(line_of(frame(0x080, {}), 5), "(0000000000.000005) can0 080#\n");
  EXPECT_EQ(line_of(frame(0x1ABCDEF | CAN_EFF_FLAG, {0x01}), 1'000'000), "(0000000001.000000) can0 01ABCDEF#01\n");
  EXPECT_EQ(line_of(frame(0x701 | CAN_RTR_FLAG, {}), 0, "vcan0"), "(0000000000.000000) vcan0 701#R\n");
  EXPECT_EQ(line_of(frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0}), 0),
            "(0000000000.000000) can0 20000040#0000000000000000\n");
  char tiny[10];
  EXPECT_EQ(format_candump(frame(0x123, {1}), 0, "can0", tiny, sizeof tiny), 0u);  // does not fit: nothing
}

TEST(Candump, ParsesWhatItWritesBack) {
  for (const can_frame& f :
       {frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}), frame(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}), frame(0x080, {}),
        frame(0x1FFFFFFF | CAN_EFF_FLAG, {9}), frame(0x0601 | CAN_RTR_FLAG, {})}) {
    std::string line = line_of(f, 1'765'000'000'000'001);
    line.pop_back();
    std::string why;
    const auto r = parse_candump(line, &why);
    ASSERT_TRUE(r) << line << ": " << why;
    EXPECT_EQ(r->time_us, 1'765'000'000'000'001);
    EXPECT_EQ(r->iface, "can0");
    EXPECT_EQ(r->frame.can_id, f.can_id) << line;
    EXPECT_EQ(r->frame.can_dlc, (f.can_id & CAN_RTR_FLAG) ? 0 : f.can_dlc);
    for (int i = 0; i < f.can_dlc; ++i) EXPECT_EQ(r->frame.data[i], f.data[i]);
  }
  const auto dotted = parse_candump("(1.000001) can1 181#01.02.a0");  // canplayer's dots, lower case
  ASSERT_TRUE(dotted);
  EXPECT_EQ(dotted->frame.can_dlc, 3);
  EXPECT_EQ(dotted->frame.data[2], 0xA0);
}

TEST(Candump, NamesWhatIsWrongWithABadLine) {
  struct Case {
    const char* line;
    const char* says;
  };
  for (const Case c :
       {Case{"can0 123#00", "three fields"}, Case{"(12.34) can0 123#00", "six digits"},
        Case{"(1700000000.123456) can0 123", "no '#'"}, Case{"(1700000000.123456) can0 1234#00", "3 hex digits"},
        Case{"(1700000000.123456) can0 G23#00", "not hexadecimal"},
        Case{"(1700000000.123456) can0 123#ABC", "whole bytes"},
        Case{"(1700000000.123456) can0 123#000102030405060708", "more than 8 bytes"},
        Case{"(1700000000.123456) can0 123##100", "CAN FD"}, Case{"(1700000000.123456) can0 800#00", "above 7FF"}}) {
    std::string why;
    EXPECT_FALSE(parse_candump(c.line, &why)) << c.line;
    EXPECT_NE(why.find(c.says), std::string::npos) << c.line << " -> " << why;
  }
}

TEST(Candump, ReaderNamesFileAndLine) {
  const auto path = temp_file("candump-reader");
  {
    std::ofstream out(path);
    out << "(1700000000.000001) can0 080#01\n\n(1700000000.000002) can0 181#0102\nnot a line\n";
  }
  CandumpReader r(path.string());
  ASSERT_TRUE(r.next());
  const auto second = r.next();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->frame.can_id, 0x181u);
  try {
    r.next();
    ADD_FAILURE() << "a bad line was read";
  } catch (const CandumpError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ":4:"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(CandumpReader("/nonexistent/dir/x.log"), CandumpError);
}

TEST(Candump, RecordingBusLogsEverySentAndReceivedFrameOffTheCallersThread) {
  const auto path = temp_file("candump-recorder");
  const std::int64_t t0 = realtime_us();
  {
    CandumpRecorder rec(path.string(), "heave");
    RecordingBus bus(heave::can::open_bus("inproc:candump-test"), rec);
    const auto peer = heave::can::open_bus("inproc:candump-test");
    for (std::uint8_t i = 0; i < 100; ++i) {
      const can_frame sync = frame(0x080, {i});
      ASSERT_TRUE(bus.send(sync));
      const can_frame pdo = frame(0x181, {i, 0, 0, 0, i, 0});
      ASSERT_TRUE(peer->send(pdo));
      can_frame got{};
      ASSERT_TRUE(bus.receive(got));
    }
    const can_frame burst[2] = {frame(0x080, {200}), frame(0x204, {1, 2, 3, 4})};
    EXPECT_EQ(bus.send_many(burst, 2), 2u);
    rec.stop();
    EXPECT_EQ(rec.recorded(), 202u);
    EXPECT_EQ(rec.dropped(), 0u);
    EXPECT_FALSE(rec.write_failed());
  }
  CandumpReader r(path.string());
  std::int64_t last = 0;
  int n = 0;
  while (const auto rec = r.next()) {
    EXPECT_EQ(rec->iface, "heave");
    EXPECT_GE(rec->time_us, last);  // one thread stamped them in order
    EXPECT_GE(rec->time_us, t0);
    last = rec->time_us;
    if (n < 200) {
      EXPECT_EQ(rec->frame.can_id, n % 2 == 0 ? 0x080u : 0x181u) << "line " << n + 1;
      EXPECT_EQ(rec->frame.data[0], n / 2);
    }
    ++n;
  }
  EXPECT_EQ(n, 202);
  std::filesystem::remove(path);
}

TEST(Candump, AFullRingDropsAndCountsNeverWaits) {
  const auto path = temp_file("candump-full");
  CandumpRecorder rec(path.string(), "can0");
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < 4 * CandumpRecorder::kRingFrames; ++i) accepted += rec.record(frame(0x080, {}), 0);
  rec.stop();
  EXPECT_EQ(rec.recorded() + rec.dropped(), 4 * CandumpRecorder::kRingFrames);
  EXPECT_EQ(rec.recorded(), accepted);
  EXPECT_GE(accepted, CandumpRecorder::kRingFrames);  // at least one ring's worth went through
  std::filesystem::remove(path);
  EXPECT_THROW(CandumpRecorder("/nonexistent/dir/x.log", "can0"), CandumpError);
  EXPECT_THROW(CandumpRecorder(path.string(), "has space"), CandumpError);
}

}  // namespace
}  // namespace heave::canopen
