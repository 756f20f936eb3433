#include "heave/canopen/emcy.hpp"

#include <gtest/gtest.h>

namespace heave::canopen {
namespace {

TEST(Emcy, FrameLayoutCodeLittleEndianRegisterThenFiveBytes) {
  Emcy e;
  e.node = 4;
  e.error_code = 0x2310;
  e.error_register = error_register::kGeneric | error_register::kCurrent;
  e.manufacturer = {1, 2, 3, 4, 5};
  const can_frame f = make_emcy(e);
  EXPECT_EQ(f.can_id, 0x084u);
  EXPECT_EQ(f.can_dlc, 8);
  const std::uint8_t want[8] = {0x10, 0x23, 0x03, 1, 2, 3, 4, 5};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], want[i]) << "byte " << i;
  const auto back = parse_emcy(f);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->node, 4);
  EXPECT_EQ(back->error_code, 0x2310);
  EXPECT_EQ(back->manufacturer[4], 5);
  can_frame shortf = f;
  shortf.can_dlc = 7;
  EXPECT_FALSE(parse_emcy(shortf));
  can_frame sync = f;
  sync.can_id = 0x080;  // SYNC, not node 0's EMCY
  EXPECT_FALSE(parse_emcy(sync));
}

TEST(Emcy, ErrorCodeClassNames) {
  EXPECT_EQ(emcy_class_name(0x0000), "error reset or no error");
  EXPECT_EQ(emcy_class_name(0x1000), "generic error");
  EXPECT_EQ(emcy_class_name(0x2310), "current, device output side");
  EXPECT_EQ(emcy_class_name(0x3210), "voltage inside the device");
  EXPECT_EQ(emcy_class_name(0x4210), "device temperature");
  EXPECT_EQ(emcy_class_name(0x5000), "device hardware");
  EXPECT_EQ(emcy_class_name(0x6100), "internal software");
  EXPECT_EQ(emcy_class_name(0x8130), "life guard error or heartbeat error");
  EXPECT_EQ(emcy_class_name(0x8250), "RPDO timeout");
  EXPECT_EQ(emcy_class_name(0x8299), "protocol error");
  EXPECT_EQ(emcy_class_name(0x9000), "external error");
  EXPECT_EQ(emcy_class_name(0xFF01), "device specific");
  EXPECT_EQ(emcy_class_name(0x2500), "current");  // a subclass CiA 301 leaves open
  EXPECT_EQ(emcy_class_name(0xA000), "reserved error code");
}

TEST(Emcy, ErrorRegisterBitsToNames) {
  char buf[200];
  EXPECT_EQ(error_register_names(0, buf, sizeof buf), "none");
  EXPECT_EQ(error_register_names(0x11, buf, sizeof buf), "generic error, communication error");
  EXPECT_EQ(error_register_names(0x88, buf, sizeof buf), "temperature, manufacturer specific");
  EXPECT_EQ(error_register_names(0xFF, buf, 10).size(), 10u);  // truncated to the buffer
  EXPECT_EQ(error_register_bit_name(5), "device profile specific");
  EXPECT_EQ(error_register_bit_name(8), "no such bit");
}

}  // namespace
}  // namespace heave::canopen
