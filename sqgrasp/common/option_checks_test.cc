#include "sqgrasp/common/option_checks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(CheckOption, NamesTheOwnerFieldValueAndRule) {
  EXPECT_NO_THROW(CheckOption(true, "GraspOptions", "friction_coefficient", -1.0, "unused"));
  EXPECT_THAT(
      [] {
        CheckOption(false, "GraspOptions", "friction_coefficient", -1.0,
                    "it must be in [0.001, 10]");
      },
      ThrowsMessage<std::invalid_argument>(
          "GraspOptions: friction_coefficient is -1; it must be in [0.001, 10]."));
  EXPECT_THAT([] { CheckOption(false, "X", "y", std::nan(""), "it must be finite"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("y is nan")));
}

TEST(IsFiniteIn, RejectsNanInfinityAndOutOfRange) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(IsFiniteIn(0.5, 0.0, 1.0));
  EXPECT_TRUE(IsFiniteIn(0.0, 0.0, 1.0));
  EXPECT_TRUE(IsFiniteIn(1.0, 0.0, 1.0));
  EXPECT_FALSE(IsFiniteIn(1.5, 0.0, 1.0));
  EXPECT_FALSE(IsFiniteIn(-0.5, 0.0, 1.0));
  EXPECT_FALSE(IsFiniteIn(std::nan(""), 0.0, 1.0));
  EXPECT_FALSE(IsFiniteIn(kInf, 0.0, kInf));
  EXPECT_FALSE(IsFiniteIn(-kInf, -kInf, 0.0));
  EXPECT_TRUE(IsFiniteIn(1e300, 0.0, kInf));
}

}  // namespace
}  // namespace sqgrasp
