// What the 1 kHz tick would call must never allocate (docs/can.md, "CANopen library"): a global
// operator new hook (allocation_counter.hpp) counts every allocation made while SDO transfers, the
// heartbeat consumer, the CiA 402 machines, the EMCY/NMT decoders and a RecordingBus (send and
// receive) run.
#include <unistd.h>

#include <array>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "heave/canopen/candump.hpp"
#include "heave/canopen/cia402.hpp"
#include "heave/canopen/emcy.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/canopen/sdo.hpp"
#include "heave/test/allocation_counter.hpp"

namespace heave::canopen {
namespace {

using Counting = heave::test::CountingAllocations;

TEST(CanopenAlloc, TickPathsAllocateNothing) {
  std::array<std::uint8_t, 40> domain{};
  std::uint32_t u32 = 0;
  std::array<OdEntry, 2> table{od_entry(0x2000, 1, Access::ReadWrite, u32),
                               OdEntry{0x2100, 0, Access::ReadWrite, domain, 0, true}};
  ObjectDictionary od(table);
  SdoServer server(3, od);
  SdoClient client(3);
  std::array<std::uint8_t, 40> data{}, back{};
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 7);
  const auto path = std::filesystem::temp_directory_path() / ("canopen-alloc-" + std::to_string(::getpid()) + ".log");
  CandumpRecorder recorder(path.string(), "can0");
  RecordingBus bus(heave::can::open_bus("inproc:canopen-alloc"), recorder);
  const auto peer = heave::can::open_bus("inproc:canopen-alloc");
  HeartbeatConsumer hb;
  hb.watch(1, 10'000);
  cia402::DeviceStateMachine drive;
  drive.boot();
  cia402::DriveEnabler enabler(2);
  char names[64];
  long transfers_done = 0;
  {
    Counting counting;
    for (std::int64_t t = 0; t < 2000; ++t) {
      can_frame out{}, ans{};
      // One segmented transfer each way every cycle.
      bool more = t % 2 == 0 ? client.download(0x2100, 0, data, t, out) : client.upload(0x2100, 0, back, t, out);
      while (more && server.on_frame(out, t, ans)) more = client.on_frame(ans, t, out);
      transfers_done += client.status() == SdoStatus::Done ? 1 : 0;
      hb.on_frame(make_heartbeat(1, t == 0 ? NmtState::BootUp : NmtState::Operational), t * 1000);
      HeartbeatEvent ev[2];
      hb.poll(t * 1000, ev, 2);
      drive.apply(enabler.step(drive.statusword()));
      if (t == 1000) drive.fault(0x2310);
      if (t == 1001) drive.fault_reaction_done();
      if (t == 1003) drive.clear_fault_cause();
      const auto e = parse_emcy(make_emcy(Emcy{4, 0x8130, 0x11, {}}));
      error_register_names(e->error_register, names, sizeof names);
      parse_nmt(make_nmt(NmtCommand::Start, 0));
      bus.send(make_sync(static_cast<std::uint8_t>(1 + t % 240)));
      peer->send(make_heartbeat(2, NmtState::Operational));
      can_frame rx{};
      while (bus.receive(rx)) {
      }
      while (peer->receive(rx)) {
      }
    }
    EXPECT_EQ(heave::test::allocations(), 0) << "allocations on the tick paths";
  }
  EXPECT_EQ(transfers_done, 2000);
  EXPECT_EQ(enabler.outcome(), cia402::DriveEnabler::Outcome::Enabled);
  EXPECT_EQ(enabler.fault_resets(), 2);  // the first while the cause lasted (t = 1002), the second clears it
  EXPECT_EQ(back, data);
  recorder.stop();
  EXPECT_EQ(recorder.recorded(), 4000u) << recorder.dropped()
                                        << " dropped";  // 2000 SYNCs sent, 2000 heartbeats received
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace heave::canopen
