// ParallelForOrdered: every item once, consumed in order whatever the thread
// count, and the first error (in item order) rethrown.
#include "scenes/parallel.h"

#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace sgcal {
namespace {

TEST(ParallelForOrderedTest, EveryItemOnceAndConsumedInOrder) {
  for (int threads : {1, 2, 3, 8}) {
    const size_t n = 257;
    std::vector<std::atomic<int>> calls(n);
    std::vector<size_t> consumed;
    ParallelForOrdered(
        n, threads, [&](size_t i) { ++calls[i]; },
        [&](size_t i) {
          EXPECT_EQ(calls[i].load(), 1);  // done before it is consumed
          consumed.push_back(i);
        });
    ASSERT_EQ(consumed.size(), n) << threads;
    for (size_t i = 0; i < n; ++i) {
      EXPECT_EQ(consumed[i], i);
      EXPECT_EQ(calls[i].load(), 1);
    }
  }
}

TEST(ParallelForOrderedTest, TheFirstFailingItemInOrderIsRethrownAndLaterOnesAreNotConsumed) {
  for (int threads : {1, 2, 4}) {
    std::vector<size_t> consumed;
    try {
      ParallelForOrdered(
          100, threads,
          [&](size_t i) {
            if (i == 40 || i == 70) throw std::runtime_error("item " + std::to_string(i));
          },
          [&](size_t i) { consumed.push_back(i); });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 40");
    }
    ASSERT_EQ(consumed.size(), 40u) << threads;
    EXPECT_EQ(consumed.back(), 39u);
  }
}

TEST(ParallelForOrderedTest, AnExceptionFromConsumeStopsTheLoop) {
  std::vector<size_t> consumed;
  EXPECT_THROW(ParallelForOrdered(
                   50, 2, [](size_t) {},
                   [&](size_t i) {
                     consumed.push_back(i);
                     if (i == 5) throw std::logic_error("stop");
                   }),
               std::logic_error);
  EXPECT_EQ(consumed.size(), 6u);
}

}  // namespace
}  // namespace sgcal
