#include "sqgrasp/common/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sqgrasp {
namespace {

TEST(ParallelFor, CoversEveryIndexExactlyOnce) {
  for (const int threads : {0, 1, 2}) {
    for (const std::size_t count : {0u, 1u, 7u, 1000u}) {
      for (const std::size_t grain : {1u, 16u, 5000u}) {
        std::vector<std::atomic<int>> hits(count);
        ParallelFor(count, threads, grain, [&](std::size_t begin, std::size_t end) {
          ASSERT_LE(begin, end);
          ASSERT_LE(end, count);
          for (std::size_t k = begin; k < end; ++k) ++hits[k];
        });
        for (std::size_t k = 0; k < count; ++k) {
          EXPECT_EQ(hits[k].load(), 1)
              << "index " << k << " of " << count << ", " << threads << " threads, grain " << grain;
        }
      }
    }
  }
}

TEST(ParallelFor, RunsInlineOnTheCallerWithOneThread) {
  const std::thread::id caller = std::this_thread::get_id();
  std::set<std::thread::id> seen;
  ParallelForEach(100, 1, [&](std::size_t) { seen.insert(std::this_thread::get_id()); });
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(*seen.begin(), caller);
}

TEST(ParallelFor, RethrowsATaskException) {
  EXPECT_THROW(ParallelForEach(64, 2,
                               [](std::size_t k) {
                                 if (k == 17) throw std::runtime_error("task 17");
                               }),
               std::runtime_error);
}

TEST(ParallelFor, RefusesBadArguments) {
  const auto nothing = [](std::size_t, std::size_t) {};
  EXPECT_THROW(ParallelFor(10, -1, 1, nothing), std::invalid_argument);
  EXPECT_THROW(ParallelFor(10, 2, 0, nothing), std::invalid_argument);
}

}  // namespace
}  // namespace sqgrasp
