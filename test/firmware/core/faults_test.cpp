// The fault table (docs/faults.md): codes, names and actions are a contract with the host and the
// people reading HEAVE_STATUS, so they are pinned here code by code.
#include "heave/rig/faults.hpp"

#include <cctype>
#include <cstdint>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

namespace heave::rig {
namespace {

struct Expected {
  FaultCode code;
  int number;
  std::string_view name;
  FaultAction action;
};

// docs/faults.md's table: code, name, action.
constexpr FaultAction D = FaultAction::DisableNow;
constexpr FaultAction C = FaultAction::ControlledStop;
constexpr Expected kDocumented[] = {
    {FaultCode::NonFinite, 1, "NON_FINITE", D},
    {FaultCode::TravelLimit, 2, "TRAVEL_LIMIT", D},
    {FaultCode::SpeedLimit, 3, "SPEED_LIMIT", D},
    {FaultCode::SaturationTooLong, 4, "SATURATION_TOO_LONG", D},
    {FaultCode::SensorTimeout, 5, "SENSOR_TIMEOUT", D},
    {FaultCode::LinearEncoderJump, 6, "LINEAR_ENCODER_JUMP", D},
    {FaultCode::RotaryEncoderJump, 7, "ROTARY_ENCODER_JUMP", D},
    {FaultCode::EncoderSignal, 8, "ENCODER_SIGNAL", D},
    {FaultCode::LoadCellOverRange, 9, "LOADCELL_OVER_RANGE", D},
    {FaultCode::CanBusOff, 10, "CAN_BUS_OFF", D},
    {FaultCode::CanErrorPassive, 11, "CAN_ERROR_PASSIVE", C},
    {FaultCode::CanRxOverflow, 12, "CAN_RX_OVERFLOW", C},
    {FaultCode::DriveEmergency, 13, "DEVICE_EMERGENCY", D},
    {FaultCode::DriveFault, 14, "DRIVE_FAULT", D},
    {FaultCode::HeartbeatLost, 15, "HEARTBEAT_LOST", D},
    {FaultCode::HostWatchdog, 16, "HOST_WATCHDOG", C},
    {FaultCode::StrokeMismatch, 17, "STROKE_MISMATCH", D},
    {FaultCode::CenteringTimeout, 18, "CENTERING_TIMEOUT", D},
    {FaultCode::TareNotAtRest, 19, "TARE_NOT_AT_REST", D},
    {FaultCode::DeviceNotOperational, 20, "DEVICE_NOT_OPERATIONAL", D},
    {FaultCode::DeviceConfig, 21, "DEVICE_CONFIG", D},
    {FaultCode::DriveLeftOperation, 22, "DRIVE_LEFT_OPERATION", D},
};

bool contains(const std::string& s, std::string_view part) { return s.find(part) != std::string::npos; }

TEST(Faults, CodesNamesAndActionsMatchTheDocumentedTable) {
  static_assert(static_cast<int>(std::size(kDocumented)) + 1 == kNumFaultCodes, "docs/faults.md lists codes 1..22");
  for (const Expected& e : kDocumented) {
    EXPECT_EQ(static_cast<int>(e.code), e.number) << e.name;  // the number HEAVE_STATUS carries
    const FaultInfo& fi = fault_info(e.code);
    EXPECT_EQ(fi.code, e.code) << e.name;
    EXPECT_EQ(fi.name, e.name) << e.number;
    EXPECT_EQ(fi.action, e.action) << e.name;
  }
  EXPECT_EQ(static_cast<int>(FaultCode::DriveLeftOperation), kNumFaultCodes - 1);
}

TEST(Faults, NoneIsCodeZeroAndNamedNone) {
  const FaultInfo& none = fault_info(FaultCode::None);
  EXPECT_EQ(static_cast<int>(none.code), 0);
  EXPECT_EQ(none.name, "NONE");
  EXPECT_EQ(FaultRecord{}.code, FaultCode::None);  // a default record is "no fault"
}

TEST(Faults, NamesAreDistinctUpperSnakeCaseAndLookUpTheirCode) {
  std::set<std::string_view> names;
  for (int i = 0; i < kNumFaultCodes; ++i) {
    const FaultInfo& fi = fault_info(static_cast<FaultCode>(i));
    ASSERT_FALSE(fi.name.empty()) << i;
    EXPECT_TRUE(names.insert(fi.name).second) << "duplicate name " << fi.name;
    for (char ch : fi.name) EXPECT_TRUE(std::isupper(static_cast<unsigned char>(ch)) || ch == '_') << fi.name;
    // Searching the table by name finds this code and no other.
    int found = -1, hits = 0;
    for (int j = 0; j < kNumFaultCodes; ++j) {
      if (fault_info(static_cast<FaultCode>(j)).name != fi.name) continue;
      found = j;
      ++hits;
    }
    EXPECT_EQ(hits, 1) << fi.name;
    EXPECT_EQ(found, i) << fi.name;
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kNumFaultCodes));
}

TEST(Faults, SummariesAreDistinct) {
  std::set<std::string_view> summaries;
  for (int i = 0; i < kNumFaultCodes; ++i)
    EXPECT_TRUE(summaries.insert(fault_info(static_cast<FaultCode>(i)).summary).second) << i;
}

// A code from a newer firmware or a corrupted record must not index past the table.
TEST(Faults, OutOfRangeCodesFallBackToNone) {
  static_assert(noexcept(fault_info(FaultCode::None)));
  for (std::int32_t raw : {kNumFaultCodes, kNumFaultCodes + 1, 1000, -1, std::numeric_limits<std::int32_t>::min(),
                           std::numeric_limits<std::int32_t>::max()}) {
    const FaultInfo& fi = fault_info(static_cast<FaultCode>(raw));
    EXPECT_EQ(fi.code, FaultCode::None) << raw;
    EXPECT_EQ(fi.name, "NONE") << raw;
    // Formatting such a record still keeps what was measured and when.
    const std::string msg = format_fault(FaultRecord{static_cast<FaultCode>(raw), 2.5, 1.25, 77, 3});
    EXPECT_TRUE(contains(msg, "tick 77")) << raw << ": " << msg;
  }
}

TEST(Faults, FormatNamesTheFaultTheValuesAndTheAction) {
  const FaultRecord f{FaultCode::TravelLimit, 0.0512, 0.048, 1234, 7};
  const std::string msg = format_fault(f);
  const FaultInfo& fi = fault_info(f.code);
  EXPECT_EQ(msg.rfind("TRAVEL_LIMIT: ", 0), 0u) << msg;  // the name leads, for grep
  EXPECT_TRUE(contains(msg, fi.summary)) << msg;
  EXPECT_TRUE(contains(msg, "value 0.0512")) << msg;
  EXPECT_TRUE(contains(msg, "limit 0.048")) << msg;
  EXPECT_TRUE(contains(msg, "detail 7")) << msg;
  EXPECT_TRUE(contains(msg, "tick 1234")) << msg;
  const std::string action(fault_action_name(FaultAction::DisableNow));
  ASSERT_GE(msg.size(), action.size());
  EXPECT_EQ(msg.substr(msg.size() - action.size()), action) << "ends with the action: " << msg;
}

TEST(Faults, FormatUsesEachCodesOwnAction) {
  const std::string stop(fault_action_name(FaultAction::ControlledStop));
  const std::string disable(fault_action_name(FaultAction::DisableNow));
  const std::string watchdog = format_fault(FaultRecord{FaultCode::HostWatchdog, 5.1, 5.0, 9, 0});
  EXPECT_TRUE(contains(watchdog, "HOST_WATCHDOG")) << watchdog;
  EXPECT_TRUE(contains(watchdog, stop)) << watchdog;
  EXPECT_FALSE(contains(watchdog, disable)) << watchdog;
  const std::string busoff = format_fault(FaultRecord{FaultCode::CanBusOff, 0.0, 0.0, 9, 0});
  EXPECT_TRUE(contains(busoff, disable)) << busoff;
  EXPECT_FALSE(contains(busoff, stop)) << busoff;
}

TEST(Faults, FormatKeepsExtremeValuesWhole) {
  // Non-finite and 64-bit extremes must not truncate the message's fixed buffer.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::int64_t big = std::numeric_limits<std::int64_t>::max();
  const std::string msg = format_fault(FaultRecord{FaultCode::NonFinite, nan, -std::numeric_limits<double>::max(), big,
                                                   std::numeric_limits<std::int32_t>::min()});
  EXPECT_TRUE(contains(msg, "value nan")) << msg;
  EXPECT_TRUE(contains(msg, "limit -1.79769e+308")) << msg;
  EXPECT_TRUE(contains(msg, "detail -2147483648")) << msg;
  EXPECT_TRUE(contains(msg, "tick " + std::to_string(big))) << msg;
  EXPECT_TRUE(contains(msg, "; action: ")) << msg;
}

TEST(Faults, NoFaultFormatsAsEmpty) {
  // Even with stale values left in the record, NONE means nothing to report.
  EXPECT_EQ(format_fault(FaultRecord{FaultCode::None, 3.0, 1.0, 5, 2}), "");
}

TEST(Faults, ActionNamesAreDistinctAndSayWhatHappens) {
  const std::string disable(fault_action_name(FaultAction::DisableNow));
  const std::string stop(fault_action_name(FaultAction::ControlledStop));
  EXPECT_NE(disable, stop);
  // docs/faults.md: disable now needs CLEAR_FAULT then CENTER; a controlled stop holds at READY.
  EXPECT_TRUE(contains(disable, "disabled")) << disable;
  EXPECT_TRUE(contains(disable, "CLEAR_FAULT")) << disable;
  EXPECT_TRUE(contains(disable, "CENTER")) << disable;
  EXPECT_TRUE(contains(stop, "READY")) << stop;
  EXPECT_FALSE(contains(stop, "disabled")) << stop;
}

}  // namespace
}  // namespace heave::rig
