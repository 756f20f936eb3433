#include "heave/rig/policy_table.hpp"

#include <gtest/gtest.h>

namespace heave::rig {
namespace {

PolicyEntry entry(heave::Preset p, std::int64_t seq, double amp = 0.03) {
  return PolicyEntry{heave::Waveform::from_preset(p, 1.0, amp), 1, seq};
}

TEST(PolicyTables, EmptyHasNothingToRun) {
  PolicyTables t;
  EXPECT_FALSE(t.has_active());
  const BoundaryOutcome b = t.at_boundary();
  EXPECT_FALSE(b.changed);
  EXPECT_FALSE(b.late) << "nothing ran, so nothing is late";
}

TEST(PolicyTables, LoadDoesNotTouchTheActiveTableUntilTheBoundary) {
  PolicyTables t;
  t.load(entry(heave::Preset::Sine, 1));
  EXPECT_TRUE(t.at_boundary().changed);
  EXPECT_EQ(t.active().seq, 1);
  t.load(entry(heave::Preset::Triangle, 2));
  EXPECT_EQ(t.active().seq, 1) << "the executing table is untouched mid-period";
  EXPECT_TRUE(t.has_pending());
  EXPECT_EQ(t.pending().seq, 2);
  const BoundaryOutcome b = t.at_boundary();
  EXPECT_TRUE(b.changed);
  EXPECT_TRUE(b.transient);
  EXPECT_FALSE(b.late);
  EXPECT_EQ(t.active().seq, 2);
}

TEST(PolicyTables, NothingPendingRepeatsAndIsLate) {
  PolicyTables t;
  t.load(entry(heave::Preset::Sine, 1));
  t.at_boundary();
  const BoundaryOutcome b = t.at_boundary();
  EXPECT_TRUE(b.late);
  EXPECT_FALSE(b.changed);
  EXPECT_EQ(t.active().seq, 1);
}

TEST(PolicyTables, TransientOnlyWhenTheMotionChanges) {
  PolicyTables t;
  t.load(entry(heave::Preset::Sine, 1));
  EXPECT_TRUE(t.at_boundary().transient) << "first period from rest";
  t.load(entry(heave::Preset::Sine, 2));
  const BoundaryOutcome same = t.at_boundary();
  EXPECT_TRUE(same.changed);
  EXPECT_FALSE(same.transient);
  t.load(entry(heave::Preset::Sine, 3, 0.04));
  EXPECT_TRUE(t.at_boundary().transient) << "amplitude changed";
}

TEST(PolicyTables, NewerPendingSupersedesAndClearForgets) {
  PolicyTables t;
  t.load(entry(heave::Preset::Sine, 1));
  t.load(entry(heave::Preset::Square, 2));
  EXPECT_EQ(t.superseded(), 1);
  t.at_boundary();
  EXPECT_EQ(t.active().seq, 2);
  t.load(entry(heave::Preset::Sine, 3));
  t.drop_pending();
  EXPECT_FALSE(t.has_pending());
  t.clear();
  EXPECT_FALSE(t.has_active());
}

}  // namespace
}  // namespace heave::rig
