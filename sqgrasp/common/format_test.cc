#include "sqgrasp/common/format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sqgrasp {
namespace {

TEST(FormatNumber, PrintsAsAStreamDoesByDefault) {
  EXPECT_EQ(FormatNumber(0.005), "0.005");
  EXPECT_EQ(FormatNumber(1e-9), "1e-09");
  EXPECT_EQ(FormatNumber(-3.0), "-3");
  EXPECT_EQ(FormatNumber(3.14159265358979), "3.14159");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
}

TEST(FormatNumber, SeventeenDigitsRoundTrip) {
  const double value = 0.1 + 0.2;
  EXPECT_EQ(FormatNumber(value, 17), "0.30000000000000004");
  EXPECT_EQ(std::stod(FormatNumber(value, 17)), value);
}

}  // namespace
}  // namespace sqgrasp
