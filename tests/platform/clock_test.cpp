#include "irl/platform/clock.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace irl::platform {
namespace {

TEST(MonotonicClock, NeverGoesBackwardsAndMeasuresASleep) {
  const std::uint64_t a = NowNanoseconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::uint64_t b = NowNanoseconds();
  EXPECT_GE(b - a, 20'000'000u);
  EXPECT_GE(SecondsSince(a), 0.02);
}

TEST(Deadline, ExpiresAfterItsTimeAndNeverWithoutAClock) {
  EXPECT_FALSE(Deadline().Expired());
  EXPECT_FALSE(Deadline().bounded());
  EXPECT_TRUE(DeadlineAfterSeconds(0.0).Expired());
  EXPECT_TRUE(DeadlineAfterSeconds(-1.0).Expired());
  const Deadline later = DeadlineAfterSeconds(0.02);
  EXPECT_TRUE(later.bounded());
  EXPECT_FALSE(DeadlineAfterSeconds(3600.0).Expired());
  std::this_thread::sleep_for(std::chrono::milliseconds(25));
  EXPECT_TRUE(later.Expired());
  EXPECT_FALSE(DeadlineAfterSeconds(1e300).bounded());
}

/// A clock that counts its readings.
std::uint64_t CountingNow(const void* context) {
  auto* reads = const_cast<int*>(static_cast<const int*>(context));
  return static_cast<std::uint64_t>(++*reads);
}

TEST(Deadline, OneWatchingItsClockReadsItAtEveryCheckAndNeverExpires) {
  int reads = 0;
  const Deadline watching = Deadline::Watching(Clock{&CountingNow, &reads});
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(watching.Expired());
  EXPECT_EQ(reads, 5);
  EXPECT_FALSE(watching.bounded());
  EXPECT_TRUE(watching.watched());
  // Without a limit and not watching, the clock is never read.
  reads = 0;
  const Deadline never = Deadline::AfterSeconds(Clock{&CountingNow, &reads}, 1e300);
  EXPECT_EQ(reads, 1);  // the reading that set the limit
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(never.Expired());
  EXPECT_EQ(reads, 1);
  EXPECT_FALSE(never.watched());
  EXPECT_FALSE(Deadline().watched());
}

}  // namespace
}  // namespace irl::platform
