// Watched time (session/supervisor/watched_time.hpp): the supervisor's clock
// for sensor ages, which leaves out the control loop's own stalls.
#include "session/supervisor/watched_time.hpp"

#include <gtest/gtest.h>

namespace bws::supervisor {
namespace {

TEST(WatchedTime, AStallIsLeftOutOfAgesThatSpanIt) {
  WatchedTime w(1000);
  for (int64_t t = 0; t <= 10'000; t += 1000) w.tick(t);
  w.tick(40'000);  // a 30 ms gap: 29 ms unwatched
  w.tick(41'000);
  EXPECT_EQ(w.stalls(), 1);
  EXPECT_EQ(w.unwatched_us(), 29'000);
  EXPECT_EQ(w.longest_gap_us(), 30'000);
  EXPECT_EQ(w.age_us(41'000, 5'000), 36'000 - 29'000);  // seen before the stall
  EXPECT_EQ(w.age_us(41'000, 40'000), 1'000);           // seen at the tick back
  EXPECT_EQ(w.age_us(41'000, 20'000), 0);               // seen during the stall (another thread): never negative
}

TEST(WatchedTime, GapsUpToTwoPeriodsAreNotStalls) {
  WatchedTime w(1000);
  int64_t t = 0;
  for (int i = 0; i < 100; ++i) w.tick(t += (i % 2 ? 2000 : 1000));
  EXPECT_EQ(w.stalls(), 0);
  EXPECT_EQ(w.age_us(t, 0), t);
}

// More stalls than are held: an age older than all of them discounts only the
// stalls held, less the oldest (longer than the true watched age: the safe side).
TEST(WatchedTime, BeyondTheStallsHeldAnAgeErrsLong) {
  WatchedTime w(1000);
  int64_t t = 0;
  w.tick(t);
  for (int i = 0; i < 40; ++i) {
    w.tick(t += 10'000);  // each gap leaves 9 ms unwatched
    for (int k = 0; k < 90; ++k) w.tick(t += 1000);
  }
  EXPECT_EQ(w.stalls(), 40);
  EXPECT_EQ(w.unwatched_us(), 40 * 9'000);
  const int64_t true_watched = t - 40 * 9'000;
  const int64_t age = w.age_us(t, 0);
  EXPECT_GT(age, true_watched);
  EXPECT_EQ(age, t - 31 * 9'000);
  // A stamp after the eighth stall's resumption is within the ring: exact.
  const int64_t since = 9 * 100'000 + 5'000;
  EXPECT_EQ(w.age_us(t, since), (t - since) - (40 - 9) * 9'000);
}

}  // namespace
}  // namespace bws::supervisor
