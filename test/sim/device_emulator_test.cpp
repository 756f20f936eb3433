// The four CANopen devices on the in-process bus: NMT and boot-up, SDO configuration, the CiA 402
// drive, lockstep TPDOs, heartbeats and every fault hook. Frames are laid out by hand from
// docs/can.md's tables, not by the code under test.
#include "heave/sim/device_emulator.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/canopen/nmt.hpp"
#include "heave/canopen/sdo.hpp"
#include "heave/common/can_bus.hpp"
#include "heave/common/can_bus_hub.hpp"

using namespace heave::sim;
namespace rig_spec = heave::rig_spec;
namespace can = heave::can;
namespace co = heave::canopen;

namespace {

std::int32_t i32_at(const can_frame& f, int at) {
  return static_cast<std::int32_t>(std::uint32_t(f.data[at]) | std::uint32_t(f.data[at + 1]) << 8 |
                                   std::uint32_t(f.data[at + 2]) << 16 | std::uint32_t(f.data[at + 3]) << 24);
}
std::uint16_t u16_at(const can_frame& f, int at) {
  return static_cast<std::uint16_t>(f.data[at] | f.data[at + 1] << 8);
}

struct Rig {
  explicit Rig(const char* name, FaultSpec faults = {}, double noise = 0.0)
      : rig_bus(can::open_bus(std::string("inproc:") + name)),
        dev_bus(can::open_bus(std::string("inproc:") + name)),
        plant([noise] {
          PlantConfig c = PlantConfig::for_wing(Wing::Rigid);
          c.noise_level = noise;
          return c;
        }()),
        devices(plant, *dev_bus, faults, 7) {}

  std::vector<can_frame> drain() {
    devices.poll();
    std::vector<can_frame> out;
    can_frame f{};
    while (rig_bus->receive(f)) out.push_back(f);
    return out;
  }
  std::vector<can_frame> send(const can_frame& f) {
    rig_bus->send(f);
    return drain();
  }
  // Power on, cyclic synchronous torque, NMT start: every device operational with its power-on mapping.
  std::vector<can_frame> start() {
    devices.boot();
    auto boot = drain();
    std::array<std::uint8_t, 1> cst{10};
    EXPECT_EQ(sdo(4, false, 0x6060, 0, cst).status(), co::SdoStatus::Done);
    send(co::make_nmt(co::NmtCommand::Start, 0));
    return boot;
  }
  // One tick: the drive's RPDO1 (controlword, target torque per mille of 100 mN m), then SYNC.
  std::vector<can_frame> tick(std::uint16_t controlword = 0, std::int16_t permille = 0) {
    can_frame r{};
    r.can_id = 0x204;
    r.can_dlc = 4;
    r.data[0] = std::uint8_t(controlword), r.data[1] = std::uint8_t(controlword >> 8);
    r.data[2] = std::uint8_t(permille), r.data[3] = std::uint8_t(std::uint16_t(permille) >> 8);
    rig_bus->send(r);
    return send(co::make_sync(1));
  }
  // One SDO transfer with node `node`, to its end.
  co::SdoClient sdo(std::uint8_t node, bool upload, std::uint16_t index, std::uint8_t sub,
                    std::span<std::uint8_t> data) {
    co::SdoClient c(node);
    can_frame f{};
    const bool ok = upload ? c.upload(index, sub, data, 0, f) : c.download(index, sub, data, 0, f);
    EXPECT_TRUE(ok);
    for (int i = 0; i < 20 && c.status() == co::SdoStatus::Busy; ++i) {
      for (const can_frame& a : send(f)) {
        can_frame next{};
        if (c.on_frame(a, 0, next)) f = next;
      }
    }
    return c;
  }

  std::unique_ptr<can::Bus> rig_bus, dev_bus;
  Plant plant;
  DeviceEmulator devices;
};

int count_id(const std::vector<can_frame>& frames, canid_t id) {
  int n = 0;
  for (const auto& f : frames) n += f.can_id == id;
  return n;
}
const can_frame* find_id(const std::vector<can_frame>& frames, canid_t id) {
  for (const auto& f : frames)
    if (f.can_id == id) return &f;
  return nullptr;
}

}  // namespace

TEST(DeviceEmulator, BootsPreOperationalAndSendsPdosOnlyWhenStarted) {
  Rig rig("emu-boot");
  rig.devices.boot();
  const auto boot = rig.drain();
  for (canid_t id : {0x701u, 0x702u, 0x703u, 0x704u}) {
    ASSERT_EQ(count_id(boot, id), 1) << std::hex << id;
    EXPECT_EQ(find_id(boot, id)->data[0], 0x00) << "boot-up";
  }
  EXPECT_EQ(rig.devices.nmt_state(can::Node::Drive), co::NmtState::PreOperational);
  EXPECT_EQ(count_id(rig.tick(), 0x181), 0) << "no PDO in pre-operational";
  rig.send(co::make_nmt(co::NmtCommand::Start, 0));
  const auto frames = rig.tick();
  ASSERT_NE(find_id(frames, 0x181), nullptr);
  EXPECT_EQ(find_id(frames, 0x181)->can_dlc, 6);
  EXPECT_EQ(i32_at(*find_id(frames, 0x181), 0), rig_spec::kLinearEncoderZeroCounts);
  EXPECT_EQ(find_id(frames, 0x182)->can_dlc, 6);
  EXPECT_EQ(find_id(frames, 0x183)->can_dlc, 5);
  EXPECT_EQ(find_id(frames, 0x184)->can_dlc, 8);
  EXPECT_EQ(u16_at(*find_id(frames, 0x184), 0) & 0x6F, 0x40) << "Switch on disabled";
  EXPECT_EQ(count_id(frames, 0x284), 0) << "TPDO2 is invalid until configured";
  EXPECT_EQ(rig.devices.stats().syncs, 2u);
  EXPECT_DOUBLE_EQ(rig.plant.truth().t_s, 2 * rig_spec::kTick_s);  // exactly one tick per SYNC
}

TEST(DeviceEmulator, SdoReadsIdentityAndWritesAMappingByTheRules) {
  Rig rig("emu-sdo");
  rig.devices.boot();
  rig.drain();
  std::array<std::uint8_t, 4> v{};
  auto c = rig.sdo(4, true, 0x1018, 1, v);
  ASSERT_EQ(c.status(), co::SdoStatus::Done);
  EXPECT_EQ(v[0] | v[1] << 8 | v[2] << 16 | v[3] << 24, 0x48454156);
  c = rig.sdo(4, true, 0x1000, 0, v);
  EXPECT_EQ(v[0] | v[1] << 8, 402);
  std::array<std::uint8_t, 1> zero{0};
  c = rig.sdo(1, false, 0x1A00, 0, zero);
  EXPECT_EQ(c.abort_code(), co::sdo_abort::kParameterIncompatible) << "TPDO1 is valid: its mapping is locked";
  // TPDO2 of the drive: invalid at power-on, so it may be mapped, then made valid.
  std::array<std::uint8_t, 4> entry{0x20, 0x00, 0x64, 0x60};  // 6064h:00, 32 bits
  EXPECT_EQ(rig.sdo(4, false, 0x1A01, 1, entry).abort_code(), co::sdo_abort::kParameterIncompatible)
      << "entries are written with subindex 0 = 0";
  EXPECT_EQ(rig.sdo(4, false, 0x1A01, 0, zero).status(), co::SdoStatus::Done);
  EXPECT_EQ(rig.sdo(4, false, 0x1A01, 1, entry).status(), co::SdoStatus::Done);
  std::array<std::uint8_t, 1> one{1};
  EXPECT_EQ(rig.sdo(4, false, 0x1A01, 0, one).status(), co::SdoStatus::Done);
  std::array<std::uint8_t, 4> cob{0x84, 0x02, 0, 0};
  EXPECT_EQ(rig.sdo(4, false, 0x1801, 1, cob).status(), co::SdoStatus::Done);
  std::array<std::uint8_t, 4> bad{0x20, 0x00, 0x99, 0x29};  // 2999h: no such object
  std::array<std::uint8_t, 4> off{0x84, 0x02, 0, 0x80};
  EXPECT_EQ(rig.sdo(1, false, 0x1800, 1, off).status(), co::SdoStatus::Done);
  std::array<std::uint8_t, 1> none{0};
  EXPECT_EQ(rig.sdo(1, false, 0x1A00, 0, none).status(), co::SdoStatus::Done);
  EXPECT_EQ(rig.sdo(1, false, 0x1A00, 1, bad).status(), co::SdoStatus::Done);
  EXPECT_EQ(rig.sdo(1, false, 0x1A00, 0, one).abort_code(), co::sdo_abort::kNotMappable);
  rig.send(co::make_nmt(co::NmtCommand::Start, 0));
  EXPECT_EQ(rig.sdo(4, false, 0x1A01, 0, one).abort_code(), co::sdo_abort::kDeviceState) << "not in operational";
  const auto frames = rig.tick();
  ASSERT_NE(find_id(frames, 0x284), nullptr);
  EXPECT_EQ(find_id(frames, 0x284)->can_dlc, 4);
  EXPECT_EQ(count_id(frames, 0x181), 0) << "linear TPDO1 was left invalid";
}

TEST(DeviceEmulator, TheDriveWalksCia402AndTorqueFlowsOnlyInOperationEnabled) {
  Rig rig("emu-drive");
  rig.start();
  for (int k = 0; k < 20; ++k) rig.tick(0x0000, 5000);
  EXPECT_EQ(rig.plant.truth().z_m, 0.0);
  rig.tick(0x0006, 5000);  // shutdown -> Ready to switch on
  rig.tick(0x0007, 5000);  // switch on -> Switched on
  EXPECT_EQ(rig.plant.truth().z_m, 0.0) << "no torque before Operation enabled";
  for (int k = 0; k < 20; ++k) rig.tick(0x000F, 5000);
  EXPECT_GT(rig.plant.truth().z_m, 1e-4);
  EXPECT_TRUE(rig.devices.drive_enabled());
  EXPECT_NEAR(rig.devices.commanded_torque_Nm(), 0.5, 1e-12);
  const auto frames = rig.tick(0x000F, 5000);
  const can_frame& d = *find_id(frames, 0x184);
  EXPECT_EQ(u16_at(d, 0) & 0x6F, 0x27) << "Operation enabled";
  EXPECT_GT(static_cast<std::int16_t>(u16_at(d, 4)), 0) << "current actual";
  rig.tick(0x0000, 5000);
  EXPECT_FALSE(rig.devices.drive_enabled()) << "disable voltage";
}

TEST(DeviceEmulator, HeartbeatsEvery100msFromEveryDevice) {
  Rig rig("emu-heartbeat");
  rig.start();
  int beats = 0;
  for (int k = 0; k < 1000; ++k)
    for (const auto& f : rig.tick()) beats += (f.can_id >= 0x701 && f.can_id <= 0x704 && f.data[0] == 0x05);
  EXPECT_EQ(beats, 4 * 10);  // t = 0.1, 0.2, ..., 1.0 s
}

TEST(DeviceEmulator, SilencedDeviceNeverAnswers) {
  FaultSpec f;
  f.silent = can::Node::LoadCell;
  Rig rig("emu-silence", f);
  std::vector<can_frame> all = rig.start();
  for (int k = 0; k < 200; ++k)
    for (const auto& fr : rig.tick()) all.push_back(fr);
  EXPECT_EQ(count_id(all, 0x183), 0);
  EXPECT_EQ(count_id(all, 0x703), 0);
  EXPECT_EQ(count_id(all, 0x181), 200);
}

TEST(DeviceEmulator, DropsTheRequestedFractionOfPdos) {
  FaultSpec f;
  f.drop_fraction = 0.3;
  Rig rig("emu-drop", f);
  EXPECT_EQ(count_id(rig.start(), 0x701), 1) << "boot-ups are not dropped";
  std::vector<can_frame> all;
  for (int k = 0; k < 500; ++k)
    for (const auto& fr : rig.tick()) all.push_back(fr);
  const double pdos = count_id(all, 0x181) + count_id(all, 0x182) + count_id(all, 0x183) + count_id(all, 0x184);
  EXPECT_NEAR(pdos / 2000.0, 0.7, 0.05);
  EXPECT_GT(rig.devices.stats().frames_dropped, 500u);
}

TEST(DeviceEmulator, EncoderJumpOverRangeAndDriveFault) {
  FaultSpec f = FaultSpec::parse("encoder-jump=0.05:1000,overrange=0.1,drive-fault=0.15");
  Rig rig("emu-faults", f);
  rig.start();
  rig.tick(0x0006);
  rig.tick(0x0007);
  bool jumped = false, over = false, faulted = false;
  int emcy_lc = 0, emcy_drive = 0;
  for (int k = 0; k < 200; ++k) {
    for (const auto& fr : rig.tick(0x000F, 2000)) {
      if (fr.can_id == 0x181 &&
          i32_at(fr, 0) - rig_spec::kLinearEncoderZeroCounts - std::lround(rig.plant.truth().z_m * 1e6) == 1000)
        jumped = true;
      if (fr.can_id == 0x183 && (fr.data[4] & 0x02)) over = true;
      if (fr.can_id == 0x184 && (u16_at(fr, 0) & 0x0008)) {
        faulted = true;
        EXPECT_NE(u16_at(fr, 0) & 0x6F, 0x27);
        EXPECT_NE(u16_at(fr, 6), 0) << "603Fh error code";
      }
      emcy_lc += fr.can_id == 0x083 && u16_at(fr, 0) == 0x8110;
      emcy_drive += fr.can_id == 0x084 && u16_at(fr, 0) == 0x2310;
    }
    if (k == 45) {
      EXPECT_FALSE(jumped);
    }
  }
  EXPECT_TRUE(jumped);
  EXPECT_TRUE(over);
  EXPECT_TRUE(faulted);
  EXPECT_EQ(emcy_lc, 1);
  EXPECT_EQ(emcy_drive, 1);
  EXPECT_EQ(rig.plant.truth().motor_torque_Nm, 0.0);              // a faulted drive puts out no torque
  for (int k = 0; k < 5; ++k) rig.tick(k % 2 ? 0x0080 : 0x0000);  // fault resets: the cause stays
  EXPECT_TRUE(rig.devices.drive_faulted());
}

TEST(DeviceEmulator, CanopenFaultHooks) {
  Rig rig("emu-hooks", FaultSpec::parse("sdo-abort=drive:6060,drive-disable=0.05,heartbeat-stop=rotary:0.25,"
                                        "emcy=loadcell:0.02:5030"));
  rig.devices.boot();
  rig.drain();
  std::array<std::uint8_t, 1> mode{10};
  EXPECT_EQ(rig.sdo(4, false, 0x6060, 0, mode).abort_code(), 0x08000020u);
  rig.send(co::make_nmt(co::NmtCommand::Start, 0));
  rig.tick(0x0006);
  rig.tick(0x0007);
  int emcy = 0, rotary_beats = 0, linear_beats = 0;
  bool enabled_once = false;
  for (int k = 0; k < 600; ++k) {
    for (const auto& fr : rig.tick(0x000F)) {
      emcy += fr.can_id == 0x083 && u16_at(fr, 0) == 0x5030;
      rotary_beats += fr.can_id == 0x702;
      linear_beats += fr.can_id == 0x701;
    }
    enabled_once = enabled_once || rig.devices.drive_enabled();
    if (k == 60) {
      EXPECT_FALSE(rig.devices.drive_enabled()) << "left Operation enabled at 0.05 s";
    }
  }
  EXPECT_TRUE(enabled_once);
  EXPECT_EQ(emcy, 1);
  EXPECT_EQ(rotary_beats, 2) << "0.1 and 0.2 s, then silent";
  EXPECT_EQ(linear_beats, 6);
}

TEST(DeviceEmulator, IgnoresFramesNotForTheDevices) {
  Rig rig("emu-ignore");
  can_frame time{};
  time.can_id = 0x100;
  time.can_dlc = 6;
  rig.devices.handle(time);
  EXPECT_EQ(rig.devices.stats().ignored, 1u);
  EXPECT_EQ(rig.devices.stats().syncs, 0u);
}

// The path heave-sim takes for unix:@NAME: the emulator sits on the hub, the rig is a client.
TEST(DeviceEmulator, AnswersARigClientThroughTheUnixHub) {
  const std::string name = "heave-sim-emu-test-" + std::to_string(::getpid());
  can::UnixBusHub hub(name);
  Plant plant([] {
    PlantConfig c = PlantConfig::for_wing(Wing::Rigid);
    c.noise_level = 0.0;
    return c;
  }());
  DeviceEmulator devices(plant, hub, {}, 3);
  devices.boot();
  const auto client = can::open_bus("unix:@" + name);
  ASSERT_TRUE(client->send(co::make_nmt(co::NmtCommand::Start, 0)));
  int pdos = 0;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(client->send(co::make_sync(std::uint8_t(k + 1))));
    for (int spin = 0; spin < 200 && devices.stats().syncs < std::uint64_t(k + 1); ++spin) {
      hub.wait_readable(std::chrono::milliseconds(5));
      devices.poll();
    }
    can_frame f{};
    for (int spin = 0; spin < 200; ++spin) {
      hub.pump();
      if (client->wait_readable(std::chrono::milliseconds(5)))
        while (client->receive(f)) pdos += (f.can_id >= 0x181 && f.can_id <= 0x184);
      if (pdos >= 4 * (k + 1)) break;
    }
  }
  EXPECT_EQ(devices.stats().syncs, 5u);
  EXPECT_EQ(pdos, 20);
}
