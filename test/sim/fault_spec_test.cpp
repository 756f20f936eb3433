#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "heave/sim/device_emulator.hpp"

using heave::sim::FaultSpec;

TEST(FaultSpec, EmptyMeansNoFaults) {
  const FaultSpec f = FaultSpec::parse("");
  EXPECT_EQ(f.drop_fraction, 0.0);
  EXPECT_FALSE(f.silent.has_value());
  EXPECT_LT(f.encoder_jump_at_s, 0.0);
  EXPECT_LT(f.over_range_at_s, 0.0);
  EXPECT_LT(f.drive_fault_at_s, 0.0);
}

TEST(FaultSpec, ParsesEveryItem) {
  const FaultSpec f = FaultSpec::parse("drop=0.25,silence=rotary,encoder-jump=1.5:-400,overrange=2,drive-fault=3.25");
  EXPECT_DOUBLE_EQ(f.drop_fraction, 0.25);
  ASSERT_TRUE(f.silent.has_value());
  EXPECT_EQ(*f.silent, heave::can::Node::RotaryEncoder);
  EXPECT_DOUBLE_EQ(f.encoder_jump_at_s, 1.5);
  EXPECT_EQ(f.encoder_jump_counts, -400);
  EXPECT_DOUBLE_EQ(f.over_range_at_s, 2.0);
  EXPECT_DOUBLE_EQ(f.drive_fault_at_s, 3.25);
}

TEST(FaultSpec, BadInputNamesTheItemAndTheAcceptedForms) {
  auto message = [](const char* text) {
    try {
      FaultSpec::parse(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("drop=1.5").find("[0, 1]"), std::string::npos);
  EXPECT_NE(message("silence=gyro").find("linear, rotary, loadcell or drive"), std::string::npos);
  EXPECT_NE(message("encoder-jump=2").find("T:COUNTS"), std::string::npos);
  EXPECT_NE(message("overrange=-1").find(">= 0"), std::string::npos);
  EXPECT_NE(message("overrange=soon").find("not a number"), std::string::npos);
  EXPECT_NE(message("melt=1").find("unknown item 'melt'"), std::string::npos);
  EXPECT_NE(message("drop").find("no '='"), std::string::npos);
}
