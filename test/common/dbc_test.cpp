// Keeps common/heave.dbc honest: every message the codec encodes is decoded here from the DBC's own
// BO_/SG_ definitions (a minimal reader of the subset the file uses) and must give the same values.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "heave/common/can_frames.hpp"

namespace heave::can {
namespace {

struct Signal {
  int start = 0, length = 0;
  bool is_signed = false;
  double factor = 1, offset = 0;
};
struct Message {
  unsigned id = 0;
  int dlc = 0;
  std::map<std::string, Signal> signals;
};

std::map<unsigned, Message> read_dbc(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::map<unsigned, Message> out;
  const std::regex bo(R"(^BO_ (\d+) \w+: (\d+) \w+)");
  const std::regex sg(R"(^ SG_ (\w+) : (\d+)\|(\d+)@1([+-]) \(([-0-9.e]+),([-0-9.e]+)\))");
  std::string line;
  Message* cur = nullptr;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, bo)) {
      const unsigned id = std::stoul(m[1]);
      out[id] = Message{id, std::stoi(m[2]), {}};
      cur = &out[id];
    } else if (cur && std::regex_search(line, m, sg)) {
      cur->signals[m[1]] = Signal{std::stoi(m[2]), std::stoi(m[3]), m[4] == "-", std::stod(m[5]), std::stod(m[6])};
    } else if (line.empty()) {
      cur = nullptr;
    }
  }
  return out;
}

double value(const Message& msg, const can_frame& f, const std::string& name) {
  EXPECT_EQ(msg.dlc, f.can_dlc) << "DLC of 0x" << std::hex << msg.id;
  const auto it = msg.signals.find(name);
  EXPECT_NE(it, msg.signals.end()) << name;
  if (it == msg.signals.end()) return NAN;
  const Signal& s = it->second;
  std::uint64_t raw = 0;
  for (int i = 0; i < 8; ++i) raw |= std::uint64_t(f.data[i]) << (8 * i);  // little-endian (@1)
  std::uint64_t v = (raw >> s.start) & ((s.length == 64) ? ~0ull : ((1ull << s.length) - 1));
  double x = double(v);
  if (s.is_signed && (v >> (s.length - 1)) & 1) x = double(std::int64_t(v) - (std::int64_t(1) << s.length));
  return x * s.factor + s.offset;
}

class Dbc : public ::testing::Test {
 protected:
  std::map<unsigned, Message> dbc = read_dbc(HEAVE_DBC_PATH);
};

TEST_F(Dbc, EveryEncodedMessageDecodesToTheSameValues) {
  {
    auto f = encode(LinearEncoderPdo{-123456, 17, LinearEncoderPdo::kSignalError});
    const auto& m = dbc.at(f.can_id);
    EXPECT_NEAR(value(m, f, "position"), -0.123456, 1e-12);
    EXPECT_EQ(value(m, f, "counter"), 17);
    EXPECT_EQ(value(m, f, "signal_error"), 1);
  }
  {
    auto f = encode(RotaryEncoderPdo{-5001, 3, RotaryEncoderPdo::kIndexSeen});
    const auto& m = dbc.at(f.can_id);
    EXPECT_EQ(value(m, f, "counts"), -5001);
    EXPECT_EQ(value(m, f, "index_seen"), 1);
    EXPECT_EQ(value(m, f, "signal_error"), 0);
  }
  {
    auto f = encode(LoadCellPdo{-8000000, 250, LoadCellPdo::kOverRange});
    const auto& m = dbc.at(f.can_id);
    EXPECT_EQ(value(m, f, "raw"), -8000000);
    EXPECT_EQ(value(m, f, "counter"), 250);
    EXPECT_EQ(value(m, f, "over_range"), 1);
  }
  {
    auto f = encode(DrivePdo{-1234, 9, DrivePdo::kFault | DrivePdo::kCurrentLimit, 0x2310});
    const auto& m = dbc.at(f.can_id);
    EXPECT_NEAR(value(m, f, "current"), -1.234, 1e-12);
    EXPECT_EQ(value(m, f, "enabled"), 0);
    EXPECT_EQ(value(m, f, "fault"), 1);
    EXPECT_EQ(value(m, f, "current_limit"), 1);
    EXPECT_EQ(value(m, f, "fault_code"), 0x2310);
  }
  {
    auto f = encode(DriveCommand{torque_to_lsb(-1.2345), 1, 77});
    const auto& m = dbc.at(f.can_id);
    EXPECT_NEAR(value(m, f, "torque"), -1.2345, 1e-9);
    EXPECT_EQ(value(m, f, "enable"), 1);
    EXPECT_EQ(value(m, f, "counter"), 77);
  }
  {
    auto f = encode(Sync{200});
    EXPECT_EQ(value(dbc.at(f.can_id), f, "counter"), 200);
  }
  for (Node n : {Node::LinearEncoder, Node::RotaryEncoder, Node::LoadCell, Node::Drive, Node::Rig}) {
    auto f = encode(Heartbeat{n, Heartbeat::kPreOperational});
    ASSERT_TRUE(dbc.count(f.can_id)) << "heartbeat of node " << int(n);
    EXPECT_EQ(value(dbc.at(f.can_id), f, "nmt_state"), 0x7F);
  }
  for (Node n : {Node::LinearEncoder, Node::RotaryEncoder, Node::LoadCell, Node::Drive}) {
    auto f = encode(Emergency{n, Emergency::kSensorFault, 0x81, {}});
    ASSERT_TRUE(dbc.count(f.can_id)) << "EMCY of node " << int(n);
    EXPECT_EQ(value(dbc.at(f.can_id), f, "error_code"), Emergency::kSensorFault);
    EXPECT_EQ(value(dbc.at(f.can_id), f, "error_register"), 0x81);
  }
}

TEST_F(Dbc, DescribesNoMessageTheCodecDoesNotKnow) {
  EXPECT_EQ(dbc.size(), 15u);  // SYNC, 4 PDOs, DRIVE_COMMAND, 4 EMCY, 5 heartbeats
  EXPECT_TRUE(dbc.count(kSyncId));
  EXPECT_TRUE(dbc.count(kDriveCommandId));
}

// A candump -l log (HEAVE_CANDUMP_LOG; scripts/vm-test.sh records one on vcan0 inside a VM): every
// frame is a classic frame, every one whose id the DBC describes has the DBC's DLC and decodes, and
// the rest are no more than the HEAVE_CANDUMP_FOREIGN frames the test injected (candump drops what
// it had queued when the link goes down mid-run, so some may be missing). Skipped without the log.
TEST_F(Dbc, DecodesACandumpLog) {
  const char* path = std::getenv("HEAVE_CANDUMP_LOG");
  if (path == nullptr) GTEST_SKIP() << "HEAVE_CANDUMP_LOG is not set (scripts/vm-test.sh sets it)";
  const char* foreign_env = std::getenv("HEAVE_CANDUMP_FOREIGN");
  const long expected_foreign = foreign_env ? std::strtol(foreign_env, nullptr, 10) : 0;
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << path;
  // "(1734512345.123456) vcan0 080#01": 3 hex digits a standard id, 8 an extended one; "R" an RTR.
  const std::regex frame(R"(^\(\d+\.\d+\) \w+ ([0-9A-F]{3}|[0-9A-F]{8})#(R\d?|(?:[0-9A-F]{2}){0,8})$)");
  std::map<unsigned, long> known;
  long foreign = 0, lines = 0;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    ++lines;
    ASSERT_TRUE(std::regex_match(line, m, frame)) << "line " << lines << " is no classic CAN frame: " << line;
    const unsigned id = std::stoul(m[1], nullptr, 16);
    const auto msg = dbc.find(id);
    if (m[1].length() == 8 || m[2].str().rfind('R', 0) == 0 || msg == dbc.end()) {
      ++foreign;
      continue;
    }
    can_frame f{};
    f.can_id = id;
    f.can_dlc = static_cast<std::uint8_t>(m[2].length() / 2);
    for (std::size_t i = 0; i < f.can_dlc; ++i)
      f.data[i] = std::uint8_t(std::stoul(m[2].str().substr(2 * i, 2), nullptr, 16));
    ASSERT_EQ(f.can_dlc, msg->second.dlc) << "line " << lines << ": " << line;
    for (const auto& [name, sig] : msg->second.signals) EXPECT_FALSE(std::isnan(value(msg->second, f, name))) << name;
    ++known[id];
  }
  EXPECT_GT(lines, 0) << path << " holds no frames";
  EXPECT_LE(foreign, expected_foreign) << "frames the DBC does not describe (extended, RTR or unknown ids)";
  if (expected_foreign > 0) {
    EXPECT_GT(foreign, 0) << "none of the injected foreign frames is in the log";
  }
  for (const auto& [id, n] : known) std::printf("candump: 0x%03X %ld frames\n", id, n);
  std::printf("candump: %ld frames, %ld decoded against the DBC, %ld foreign\n", lines, lines - foreign, foreign);
}

}  // namespace
}  // namespace heave::can
