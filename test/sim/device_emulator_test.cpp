// The four CAN devices on the in-process bus: lockstep answers, drive commands, heartbeats, faults.
#include "heave/sim/device_emulator.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/can_bus.hpp"
#include "heave/common/can_bus_hub.hpp"
#include "heave/common/can_frames.hpp"

using namespace heave::sim;
namespace rig_spec = heave::rig_spec;
namespace can = heave::can;

namespace {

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

  // One tick: optional drive command, SYNC k, the devices answer; returns every frame the rig saw.
  std::vector<can_frame> tick(std::uint8_t k, double torque_Nm = 0.0, bool enable = false) {
    rig_bus->send(can::encode(can::DriveCommand{can::torque_to_lsb(torque_Nm), std::uint8_t(enable), k}));
    rig_bus->send(can::encode(can::Sync{k}));
    devices.poll();
    std::vector<can_frame> out;
    can_frame f{};
    while (rig_bus->receive(f)) out.push_back(f);
    return out;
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

}  // namespace

TEST(DeviceEmulator, AnswersEachSyncWithFourPdosEchoingTheCounter) {
  Rig rig("emu-lockstep");
  const auto frames = rig.tick(200);
  can::LinearEncoderPdo lin;
  can::RotaryEncoderPdo rot;
  can::LoadCellPdo lc;
  can::DrivePdo drv;
  int pdos = 0;
  for (const auto& f : frames) {
    if (can::decode(f, lin)) {
      EXPECT_EQ(lin.counter, 200);
      EXPECT_EQ(lin.counts, rig_spec::kLinearEncoderZeroCounts);
      ++pdos;
    }
    if (can::decode(f, rot)) {
      EXPECT_EQ(rot.counter, 200);
      ++pdos;
    }
    if (can::decode(f, lc)) {
      EXPECT_EQ(lc.counter, 200);
      EXPECT_EQ(lc.flags, 0);
      ++pdos;
    }
    if (can::decode(f, drv)) {
      EXPECT_EQ(drv.counter, 200);
      EXPECT_EQ(drv.status & can::DrivePdo::kFault, 0);
      ++pdos;
    }
  }
  EXPECT_EQ(pdos, 4);
  EXPECT_EQ(rig.devices.stats().syncs, 1u);
  EXPECT_DOUBLE_EQ(rig.plant.truth().t_s, rig_spec::kTick_s);  // exactly one tick per SYNC
}

TEST(DeviceEmulator, DriveCommandTorqueMovesTheCrankOnlyWhenEnabled) {
  Rig rig("emu-drive");
  for (int k = 0; k < 20; ++k) rig.tick(std::uint8_t(k), 0.5, false);
  EXPECT_EQ(rig.plant.truth().z_m, 0.0);
  for (int k = 0; k < 20; ++k) rig.tick(std::uint8_t(k), 0.5, true);
  EXPECT_GT(rig.plant.truth().z_m, 1e-4);
  EXPECT_TRUE(rig.devices.drive_enabled());
  can::DrivePdo drv;
  for (const auto& f : rig.tick(21, 0.5, true))
    if (can::decode(f, drv)) {
      EXPECT_NE(drv.status & can::DrivePdo::kEnabled, 0);
      EXPECT_GT(drv.current_mA, 0);
    }
}

TEST(DeviceEmulator, HeartbeatsEvery100msFromEveryDevice) {
  Rig rig("emu-heartbeat");
  int beats = 0;
  for (int k = 0; k < 1000; ++k)
    for (const auto& f : rig.tick(std::uint8_t(k))) {
      can::Heartbeat hb;
      if (can::decode(f, hb)) ++beats;
    }
  EXPECT_EQ(beats, 4 * 11);  // on the first SYNC, then every 100 ms: t = 0.001, 0.1, ..., 1.0 s
}

TEST(DeviceEmulator, SilencedDeviceNeverAnswers) {
  FaultSpec f;
  f.silent = can::Node::LoadCell;
  Rig rig("emu-silence", f);
  std::vector<can_frame> all;
  for (int k = 0; k < 200; ++k)
    for (const auto& fr : rig.tick(std::uint8_t(k))) all.push_back(fr);
  EXPECT_EQ(count_id(all, can::pdo_id(can::Node::LoadCell)), 0);
  EXPECT_EQ(count_id(all, can::heartbeat_id(can::Node::LoadCell)), 0);
  EXPECT_EQ(count_id(all, can::pdo_id(can::Node::LinearEncoder)), 200);
}

TEST(DeviceEmulator, DropsTheRequestedFractionOfFrames) {
  FaultSpec f;
  f.drop_fraction = 0.3;
  Rig rig("emu-drop", f);
  std::vector<can_frame> all;
  for (int k = 0; k < 500; ++k)
    for (const auto& fr : rig.tick(std::uint8_t(k))) all.push_back(fr);
  const double pdos = count_id(all, 0x181) + count_id(all, 0x182) + count_id(all, 0x183) + count_id(all, 0x184);
  EXPECT_NEAR(pdos / 2000.0, 0.7, 0.05);
  EXPECT_GT(rig.devices.stats().frames_dropped, 500u);
}

TEST(DeviceEmulator, EncoderJumpOverRangeAndDriveFault) {
  FaultSpec f = FaultSpec::parse("encoder-jump=0.05:1000,overrange=0.1,drive-fault=0.15");
  Rig rig("emu-faults", f);
  bool jumped = false, over = false, faulted = false;
  int emcy_lc = 0, emcy_drive = 0;
  for (int k = 0; k < 200; ++k) {
    for (const auto& fr : rig.tick(std::uint8_t(k), 0.2, true)) {
      can::LinearEncoderPdo lin;
      can::LoadCellPdo lc;
      can::DrivePdo drv;
      can::Emergency e;
      if (can::decode(fr, lin) &&
          lin.counts - rig_spec::kLinearEncoderZeroCounts - std::lround(rig.plant.truth().z_m * 1e6) == 1000)
        jumped = true;
      if (can::decode(fr, lc) && (lc.flags & can::LoadCellPdo::kOverRange)) over = true;
      if (can::decode(fr, drv) && (drv.status & can::DrivePdo::kFault)) {
        faulted = true;
        EXPECT_EQ(drv.status & can::DrivePdo::kEnabled, 0);
        EXPECT_NE(drv.fault_code, 0);
      }
      if (can::decode(fr, e)) {
        emcy_lc += e.node == can::Node::LoadCell && e.error_code == can::Emergency::kOverRange;
        emcy_drive += e.node == can::Node::Drive && e.error_code == can::Emergency::kOverCurrent;
      }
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
  EXPECT_EQ(rig.plant.truth().motor_torque_Nm, 0.0);  // a faulted drive puts out no torque
}

TEST(DeviceEmulator, IgnoresFramesNotForTheDevices) {
  Rig rig("emu-ignore");
  rig.devices.handle(can::encode(can::Heartbeat{can::Node::Rig, can::Heartbeat::kOperational}));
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
  const auto client = can::open_bus("unix:@" + name);
  int pdos = 0;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(client->send(can::encode(can::Sync{std::uint8_t(k)})));
    for (int spin = 0; spin < 200 && devices.stats().syncs < std::uint64_t(k + 1); ++spin) {
      hub.wait_readable(std::chrono::milliseconds(5));
      devices.poll();
    }
    can_frame f{};
    for (int spin = 0; spin < 200; ++spin) {
      hub.pump();
      if (client->wait_readable(std::chrono::milliseconds(5)))
        while (client->receive(f)) {
          can::LinearEncoderPdo lin;
          if (can::decode(f, lin)) {
            EXPECT_EQ(lin.counter, k);
          }
          pdos += (f.can_id >= 0x181 && f.can_id <= 0x184);
        }
      if (pdos >= 4 * (k + 1)) break;
    }
  }
  EXPECT_EQ(devices.stats().syncs, 5u);
  EXPECT_EQ(pdos, 20);
}
