#include "sqgrasp/grasp/contacts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

int CountKind(const std::vector<ClosingLine>& lines, ClosingKind kind) {
  int n = 0;
  for (const ClosingLine& line : lines) n += line.kind == kind;
  return n;
}

TEST(ClosestNormalAngle, EqualAxesGiveTheCorrectedFortyFiveDegreePoint) {
  for (const double e : {1.2, 1.5, 1.9}) {
    const double a = 0.04;
    const double t = ClosestNormalAngle(a, a, e);
    EXPECT_NEAR(t, kPi / 4, 1e-12);
    // DESIGN.md §9: the point is (a·2^(−e/2), a·2^(−e/2)), not (a/√2, a/√2).
    EXPECT_NEAR(a * std::pow(std::cos(t), e), a * std::pow(2.0, -e / 2), 1e-12);
  }
}

TEST(ClosestNormalAngle, NormalLinePassesThroughTheCentreAndIsTheInteriorMinimum) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> axis(0.01, 0.1), exponent(1.05, 1.95);
  for (int trial = 0; trial < 200; ++trial) {
    const double a = axis(rng), b = axis(rng), e = exponent(rng);
    const double t = ClosestNormalAngle(a, b, e);
    ASSERT_GT(t, 0.0);
    ASSERT_LT(t, kPi / 2);
    EXPECT_LT(NormalLineOffset(a, b, e, t), 1e-9 * std::max(a, b));
    // Away from t*, the offset is positive on both sides: t* is the root
    // between the two corners, not one of them.
    EXPECT_GT(NormalLineOffset(a, b, e, 0.5 * t), 0.0);
    EXPECT_GT(NormalLineOffset(a, b, e, 0.5 * (t + kPi / 2)), 0.0);
  }
}

TEST(ClosestNormalAngle, RejectsExponentsAtMostOne) {
  EXPECT_THROW(ClosestNormalAngle(0.03, 0.04, 1.0), std::invalid_argument);
  EXPECT_THROW(ClosestNormalAngle(0.0, 0.04, 1.5), std::invalid_argument);
}

TEST(ClosingLines, FollowTable541) {
  // Box-like, unequal axes: the three face centres.
  const auto box = ClosingLines(Superquadric({0.03, 0.05, 0.08}, 0.2, 0.2));
  EXPECT_EQ(box.size(), 3u);
  EXPECT_EQ(CountKind(box, ClosingKind::kAxis), 3);
  // A cylinder: a round section sampled all around, plus the caps' axis.
  const auto cylinder = ClosingLines(Superquadric({0.03, 0.03, 0.08}, 0.2, 1.0));
  EXPECT_EQ(CountKind(cylinder, ClosingKind::kCircle), ContactOptions{}.circle_samples);
  EXPECT_EQ(CountKind(cylinder, ClosingKind::kAxis), 1);
  // A pinched xy section (e2 > 1): two diagonals (eq. 5.9), no face centres.
  const auto pinched = ClosingLines(Superquadric({0.03, 0.05, 0.08}, 0.5, 1.6));
  EXPECT_EQ(CountKind(pinched, ClosingKind::kDiagonal), 2);
  EXPECT_EQ(CountKind(pinched, ClosingKind::kAxis), 1);
  // An elliptic section (e2 = 1, a1 != a2): the two axes.
  const auto ellipse = ClosingLines(Superquadric({0.03, 0.05, 0.08}, 0.5, 1.0));
  EXPECT_EQ(CountKind(ellipse, ClosingKind::kAxis), 3);
}

// Property test: every line's contacts are on the surface and antipodal (the
// normal at each is along the line), for random shapes of every kind.
TEST(ClosingLines, ContactsAreOnTheSurfaceAndAntipodal) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> axis(0.01, 0.1), exponent(0.1, 1.9);
  int lines_checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Superquadric sq({axis(rng), axis(rng), axis(rng)}, exponent(rng), exponent(rng));
    ContactOptions options;
    options.equal_axes_tolerance = 0.0;  // exact shapes: no near-round tolerance
    for (const ClosingLine& line : ClosingLines(sq, options)) {
      for (const double sign : {1.0, -1.0}) {
        const Eigen::Vector3d p = sign * line.contact_O;
        EXPECT_NEAR(sq.InsideOutsideO(p), 1.0, 1e-9);
        EXPECT_GT(std::abs(sq.NormalO(p).dot(sign * line.direction_O)), 1.0 - 1e-9)
            << "e1 " << sq.e1() << " e2 " << sq.e2() << " kind " << ToString(line.kind);
      }
      EXPECT_NEAR(line.direction_O.norm(), 1.0, 1e-12);
      ++lines_checked;
    }
  }
  EXPECT_GT(lines_checked, 600);
}

}  // namespace
}  // namespace sqgrasp
