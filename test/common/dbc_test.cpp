// Keeps common/heave.dbc honest: every message the rig and the devices send is decoded here from the DBC's own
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

#include "heave/canopen/cob_id.hpp"
#include "heave/canopen/emcy.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/canopen/sdo.hpp"
#include "heave/canopen/slave.hpp"
#include "heave/rig/drivers.hpp"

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

// A device's TPDO as canopen::Slave packs it from its objects by the default mapping of docs/can.md.
struct Device {
  explicit Device(std::uint8_t node) : slave(node, canopen::Identity{}) {}
  canopen::Slave slave;
  can_frame tpdo(int n) {
    canopen::SlaveOutbox out;
    slave.on_sync(out);
    for (std::size_t i = 0; i < out.count; ++i)
      if (out.frames[i].can_id == canopen::tpdo_id(n, slave.node())) return out.frames[i];
    ADD_FAILURE() << "no TPDO" << n;
    return {};
  }
  void start() {
    canopen::SlaveOutbox out;
    slave.power_on(0, out);
    slave.on_frame(canopen::make_nmt(canopen::NmtCommand::Start, 0), 0, out);
  }
};

canopen::PdoMap map(std::initializer_list<canopen::PdoEntry> e) {
  canopen::PdoMap m;
  for (auto x : e) m.push(x);
  return m;
}

TEST_F(Dbc, EveryEncodedMessageDecodesToTheSameValues) {
  using canopen::Access;
  using canopen::od_entry;
  {
    Device d(1);
    std::int32_t pos = -123456;
    std::uint16_t alarms = 1;
    d.slave.add(od_entry(0x6004, 0, Access::ReadOnly, pos));
    d.slave.add(od_entry(0x6503, 0, Access::ReadOnly, alarms));
    d.slave.set_default_tpdo(1, map({{0x6004, 0, 32}, {0x6503, 0, 16}}), true);
    d.start();
    const can_frame f = d.tpdo(1);
    const auto& m = dbc.at(f.can_id);
    EXPECT_NEAR(value(m, f, "position"), -0.123456, 1e-12);
    EXPECT_EQ(value(m, f, "position_error"), 1);
  }
  {
    Device d(3);
    std::int32_t pv = -8000000;
    std::uint8_t status = 0x02;
    d.slave.add(od_entry(0x9130, 1, Access::ReadOnly, pv));
    d.slave.add(od_entry(0x6150, 1, Access::ReadOnly, status));
    d.slave.set_default_tpdo(1, map({{0x9130, 1, 32}, {0x6150, 1, 8}}), true);
    d.start();
    const can_frame f = d.tpdo(1);
    const auto& m = dbc.at(f.can_id);
    EXPECT_EQ(value(m, f, "process_value"), -8000000);
    EXPECT_EQ(value(m, f, "positive_overload"), 1);
    EXPECT_EQ(value(m, f, "not_valid"), 0);
  }
  {
    Device d(4);
    std::uint16_t sw = 0x0237, err = 0x2310;
    std::int16_t torque = -12345, current = 1500;
    std::int32_t position = -5001, velocity = 10000;
    d.slave.add(od_entry(0x6041, 0, Access::ReadOnly, sw));
    d.slave.add(od_entry(0x6077, 0, Access::ReadOnly, torque));
    d.slave.add(od_entry(0x6078, 0, Access::ReadOnly, current));
    d.slave.add(od_entry(0x603F, 0, Access::ReadOnly, err));
    d.slave.add(od_entry(0x6064, 0, Access::ReadOnly, position));
    d.slave.add(od_entry(0x606C, 0, Access::ReadOnly, velocity));
    d.slave.set_default_tpdo(1, map({{0x6041, 0, 16}, {0x6077, 0, 16}, {0x6078, 0, 16}, {0x603F, 0, 16}}), true);
    d.slave.set_default_tpdo(2, map({{0x6064, 0, 32}, {0x606C, 0, 32}}), true);
    d.start();
    can_frame f = d.tpdo(1);
    const auto& m = dbc.at(f.can_id);
    EXPECT_EQ(value(m, f, "state"), 0x37);
    EXPECT_EQ(value(m, f, "remote"), 1);
    EXPECT_NEAR(value(m, f, "torque_actual"), -1.2345, 1e-9) << "per mille of the rated 100 mN m";
    EXPECT_NEAR(value(m, f, "current_actual"), 1.5, 1e-9) << "per mille of the rated 1000 mA";
    EXPECT_EQ(value(m, f, "error_code"), 0x2310);
    f = d.tpdo(2);
    EXPECT_NEAR(value(dbc.at(f.can_id), f, "position_actual"), -5001 / 5000.0, 1e-9);
    EXPECT_NEAR(value(dbc.at(f.can_id), f, "velocity_actual"), 2.0, 1e-9);
  }
  {
    static const heave::rig::RigConfig defaults;  // a temporary trips GCC 12's -Wmaybe-uninitialized (cross -O3)
    const can_frame f = heave::rig::encode_drive_rpdo(defaults, 0x000F, -1.2345);
    const auto& m = dbc.at(f.can_id);
    EXPECT_NEAR(value(m, f, "target_torque"), -1.2345, 1e-9);
    EXPECT_EQ(value(m, f, "controlword"), 0x000F);
  }
  {
    const can_frame f = canopen::make_sync(200);
    EXPECT_EQ(value(dbc.at(f.can_id), f, "counter"), 200);
    const can_frame n = canopen::make_nmt(canopen::NmtCommand::ResetCommunication, 3);
    EXPECT_EQ(value(dbc.at(n.can_id), n, "command"), 0x82);
    EXPECT_EQ(value(dbc.at(n.can_id), n, "node_id"), 3);
  }
  for (std::uint8_t n = 1; n <= 4; ++n) {
    const can_frame f = canopen::make_heartbeat(n, canopen::NmtState::PreOperational);
    ASSERT_TRUE(dbc.count(f.can_id)) << "heartbeat of node " << int(n);
    EXPECT_EQ(value(dbc.at(f.can_id), f, "nmt_state"), 0x7F);
    canopen::Emcy e;
    e.node = n;
    e.error_code = 0x5030;
    e.error_register = 0x81;
    const can_frame g = canopen::make_emcy(e);
    ASSERT_TRUE(dbc.count(g.can_id)) << "EMCY of node " << int(n);
    EXPECT_EQ(value(dbc.at(g.can_id), g, "error_code"), 0x5030);
    EXPECT_EQ(value(dbc.at(g.can_id), g, "error_register"), 0x81);
    const can_frame q = canopen::sdo_frame::make(canopen::sdo_rx_id(n), 0x40, 0x1018, 2);
    ASSERT_TRUE(dbc.count(q.can_id)) << "SDO request to node " << int(n);
    EXPECT_EQ(value(dbc.at(q.can_id), q, "command_specifier"), 2) << "initiate upload";
    EXPECT_EQ(value(dbc.at(q.can_id), q, "index"), 0x1018);
    EXPECT_EQ(value(dbc.at(q.can_id), q, "subindex"), 2);
    ASSERT_TRUE(dbc.count(canopen::sdo_tx_id(n))) << "SDO response of node " << int(n);
  }
}

TEST_F(Dbc, DescribesNoMessageTheProtocolDoesNotUse) {
  // NMT, SYNC, 4 EMCY, 5 TPDOs, 1 RPDO, 4 SDO requests, 4 SDO responses, 4 heartbeats.
  EXPECT_EQ(dbc.size(), 24u);
  EXPECT_TRUE(dbc.count(canopen::kSyncId));
  EXPECT_TRUE(dbc.count(canopen::kNmtId));
  EXPECT_TRUE(dbc.count(canopen::rpdo_id(1, 4)));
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
