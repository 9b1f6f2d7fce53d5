#include "sqgrasp/common/disjoint_sets.h"

#include <gtest/gtest.h>

namespace sqgrasp {
namespace {

TEST(DisjointSets, JoinsTransitivelyWithTheSmallestMemberAsRoot) {
  DisjointSets sets(6);
  sets.Join(4, 2);
  sets.Join(2, 5);
  sets.Join(1, 3);
  EXPECT_EQ(sets.Find(5), 2);
  EXPECT_EQ(sets.Find(4), 2);
  EXPECT_EQ(sets.Find(3), 1);
  EXPECT_EQ(sets.Find(0), 0);
  EXPECT_NE(sets.Find(0), sets.Find(1));
  // Dense ids in the order asked: {0}, {2, 4, 5}, {1, 3}.
  EXPECT_EQ(sets.DenseId(0), 0);
  EXPECT_EQ(sets.DenseId(5), 1);
  EXPECT_EQ(sets.DenseId(3), 2);
  EXPECT_EQ(sets.DenseId(4), 1);
  EXPECT_EQ(sets.num_dense(), 3);
}

}  // namespace
}  // namespace sqgrasp
