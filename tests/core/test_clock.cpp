#include "core/clock.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

using namespace bws;

TEST(Clock, SimulatedScheduleHitsAbsoluteDeadlinesWithoutDrift) {
  SimClock clock(1000);
  PeriodicSchedule sched(clock, 10'000'000);  // 100 Hz
  for (int k = 1; k <= 1000; ++k) {
    EXPECT_EQ(sched.wait_next(), 0);
    ASSERT_EQ(clock.now_ns(), 1000 + int64_t{k} * 10'000'000);
  }
  EXPECT_EQ(sched.overruns(), 0u);
}

TEST(Clock, OverrunIsCountedAndScheduleKeepsItsGrid) {
  SimClock clock(0);
  PeriodicSchedule sched(clock, 1'000'000);
  sched.wait_next();                    // t = 1 ms
  clock.advance(3'500'000);             // work took 3.5 ms: deadlines at 2, 3, 4 ms missed
  sched.wait_next();
  EXPECT_EQ(sched.overruns(), 1u);
  EXPECT_EQ(clock.now_ns(), 5'000'000);  // next point on the original 1 ms grid
}

TEST(Clock, RejectsNonPositivePeriod) {
  SimClock clock;
  try {
    PeriodicSchedule s(clock, 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "schedule period must be positive, got 0 ns");
  }
}
