#include "heave/rig/spsc_queue.hpp"

#include <thread>

#include <gtest/gtest.h>

namespace heave::rig {
namespace {

TEST(SpscQueue, FifoAndBounded) {
  SpscQueue<int, 4> q;
  int v = 0;
  EXPECT_FALSE(q.pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99)) << "full: dropped, never blocks";
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.pop(v));
}

TEST(SpscQueue, TwoThreadsSeeEveryItemInOrder) {
  SpscQueue<long, 64> q;
  constexpr long kN = 200000;
  std::thread producer([&] {
    for (long i = 0; i < kN;) {
      if (q.push(i)) ++i;
    }
  });
  long expected = 0, v = 0;
  while (expected < kN) {
    if (q.pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    }
  }
  producer.join();
}

struct Pair {
  long a = 0, b = 0;  // written together: a torn read would show a != b
};

TEST(TripleBuffer, ReaderGetsNewestCompleteValues) {
  TripleBuffer<Pair> tb;
  Pair p;
  EXPECT_FALSE(tb.read(p));
  tb.publish({1, 1});
  tb.publish({2, 2});
  ASSERT_TRUE(tb.read(p));
  EXPECT_EQ(p.a, 2) << "latest wins";
  EXPECT_FALSE(tb.read(p)) << "nothing new";
  std::thread writer([&] {
    for (long i = 3; i < 300000; ++i) tb.publish({i, i});
  });
  long last = 2;
  for (int i = 0; i < 100000; ++i) {
    if (tb.read(p)) {
      ASSERT_EQ(p.a, p.b);
      ASSERT_GT(p.a, last) << "values only move forward";
      last = p.a;
    }
  }
  writer.join();
}

}  // namespace
}  // namespace heave::rig
