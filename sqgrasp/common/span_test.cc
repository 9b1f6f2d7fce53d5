#include "sqgrasp/common/span.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <numeric>
#include <vector>

namespace sqgrasp {
namespace {

TEST(Span, ViewsAVectorWithoutCopying) {
  const std::vector<int> values = {1, 2, 3, 4};
  const Span<const int> view(values);
  EXPECT_EQ(view.data(), values.data());
  EXPECT_EQ(view.size(), 4u);
  EXPECT_EQ(view[2], 3);
  EXPECT_EQ(std::accumulate(view.begin(), view.end(), 0), 10);
  EXPECT_EQ(view.front(), 1);
  EXPECT_EQ(view.back(), 4);
  EXPECT_TRUE(Span<const int>().empty());
}

TEST(Span, ReadsAFlatArrayOfCoordinatesAsPoints) {
  // The layout of an (N, 3) float64 array: x0 y0 z0 x1 y1 z1 ...
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  const double xyz[] = {1, 2, 3, 4, 5, 6};
  const Span<const Eigen::Vector3d> points(reinterpret_cast<const Eigen::Vector3d*>(xyz), 2);
  EXPECT_EQ(points[1], Eigen::Vector3d(4, 5, 6));
}

TEST(Span, WritesThroughAMutableView) {
  std::vector<int> values(3, 0);
  Span<int> view(values);
  view[1] = 7;
  EXPECT_EQ(values[1], 7);
}

}  // namespace
}  // namespace sqgrasp
