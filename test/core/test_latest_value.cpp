#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tactile_grasp_controller/core/latest_value.h"

using tactile_grasp_controller::core::LatestValue;

namespace {
struct Pair {
  long a = 0, b = 0;  // always written equal: a torn read would show a != b
};
}  // namespace

TEST(LatestValue, ReadsOnlyWhatIsNew) {
  LatestValue<int> value(5);
  int out = 0;
  EXPECT_FALSE(value.read(out));
  value.write(7);
  value.write(8);
  ASSERT_TRUE(value.read(out));
  EXPECT_EQ(out, 8);  // the newest, not every one
  EXPECT_FALSE(value.read(out));
  value.write(9);
  ASSERT_TRUE(value.read(out));
  EXPECT_EQ(out, 9);
}

TEST(LatestValue, NeverTornUnderConcurrentWrites) {
  LatestValue<Pair> value;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long i = 1; i <= 200000; ++i) value.write({i, i});
    done = true;
  });
  long last = 0, reads = 0;
  Pair out;
  for (;;) {
    // Loaded before the read: once the writer is done, a failed read means nothing is left.
    const bool finished = done.load();
    if (value.read(out)) {
      ASSERT_EQ(out.a, out.b);
      ASSERT_GE(out.a, last);  // never older than what was read before
      last = out.a;
      ++reads;
    } else if (finished) {
      break;
    }
  }
  writer.join();
  EXPECT_EQ(last, 200000);
  EXPECT_GT(reads, 0);
}
