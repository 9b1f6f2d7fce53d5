#include "sqgrasp/common/assert.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace sqgrasp {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

int CheckedIndex(int i, int n) {
  SQGRASP_DEMAND(i >= 0 && i < n, "i = " << i << ", n = " << n);
  return i;
}

TEST(Demand, PassesWhenTheInvariantHolds) { EXPECT_EQ(CheckedIndex(2, 3), 2); }

TEST(Demand, ThrowsInternalErrorWithTheFunctionConditionAndValues) {
  try {
    CheckedIndex(5, 3);
    FAIL() << "no exception";
  } catch (const InternalError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("CheckedIndex(): invariant 'i >= 0 && i < n' failed"),
                                HasSubstr("assert_test.cc:"), HasSubstr("i = 5, n = 3"),
                                HasSubstr("a bug of sqgrasp")));
    // The file name only, not the build machine's path.
    EXPECT_THAT(e.what(), Not(HasSubstr("/sqgrasp/common/")));
  }
}

TEST(Demand, IsALogicErrorForCallersThatCatchTheStandardHierarchy) {
  EXPECT_THROW(CheckedIndex(-1, 3), std::logic_error);
}

TEST(Assert, IsCheckedOnlyInDebugBuilds) {
  int evaluations = 0;
  const auto count = [&evaluations] {
    ++evaluations;
    return false;
  };
#ifdef NDEBUG
  SQGRASP_ASSERT(count(), "never evaluated");
  EXPECT_EQ(evaluations, 0);
#else
  EXPECT_THROW(SQGRASP_ASSERT(count(), "evaluated once"), InternalError);
  EXPECT_EQ(evaluations, 1);
#endif
}

}  // namespace
}  // namespace sqgrasp
