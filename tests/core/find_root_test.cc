#include "hertzcont/core/find_root.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hertzcont {
namespace {

const auto kNever = [](double, double, double) { return false; };

TEST(FindRoot, LocatesASmoothRootSuperlinearly) {
  // s^3 - 2 on [0, 2]: the root 2^(1/3); the secant's order 1.6 needs a handful of values.
  int calls = 0;
  const auto g = [&](double s, double* value) {
    ++calls;
    *value = s * s * s - 2.0;
    return true;
  };
  double root = NAN, bracket = NAN;
  bool extrapolated = true;
  ASSERT_TRUE(FindRoot(g, 0.0, -2.0, 2.0, 6.0, 1e-13, &root, &bracket, 0.0, kNever, &extrapolated));
  EXPECT_NEAR(root, std::cbrt(2.0), 1e-13);
  EXPECT_FALSE(extrapolated);
  EXPECT_LE(calls, 12);
  // The search also stops once |g| is below the value tolerance, at that estimate.
  calls = 0;
  ASSERT_TRUE(
      FindRoot(g, 0.0, -2.0, 2.0, 6.0, 1e-13, &root, &bracket, 1e-3, kNever, &extrapolated));
  EXPECT_LE(std::abs(root * root * root - 2.0), 1e-3);
  EXPECT_LT(calls, 12);
}

TEST(FindRoot, AFirstEstimateReplacesTheFirstSecantStep) {
  int calls = 0;
  double first = NAN;
  const auto g = [&](double s, double* value) {
    if (++calls == 1) first = s;
    *value = std::sin(s) - 0.5;
    return true;
  };
  double root = NAN, bracket = NAN;
  bool extrapolated = false;
  ASSERT_TRUE(FindRoot(g, 0.0, -0.5, 1.0, std::sin(1.0) - 0.5, 1e-12, &root, &bracket, 0.0, kNever,
                       &extrapolated, /*first_estimate=*/0.52));
  EXPECT_EQ(first, 0.52);
  EXPECT_NEAR(root, std::asin(0.5), 1e-12);
}

TEST(FindRoot, AnAcceptedExtrapolationEndsTheSearchWithoutEvaluatingThere) {
  // The caller's test accepts the third estimate: the root is returned at the secant's next
  // estimate from the two latest, where g was not evaluated.
  double last = NAN;
  const auto g = [&](double s, double* value) {
    last = s;
    *value = std::exp(s) - 2.0;
    return true;
  };
  const auto after_two = [](double s, double s_last, double s_older) {
    return std::abs(s - s_last) <= 1e-2 * std::abs(s_last - s_older);
  };
  double root = NAN, bracket = NAN;
  bool extrapolated = false;
  ASSERT_TRUE(FindRoot(g, 0.0, -1.0, 1.0, std::exp(1.0) - 2.0, 1e-14, &root, &bracket, 0.0,
                       after_two, &extrapolated));
  EXPECT_TRUE(extrapolated);
  EXPECT_NE(root, last);
  // Better than the latest value's point (the secant converges superlinearly there).
  EXPECT_LT(std::abs(root - std::log(2.0)), std::abs(last - std::log(2.0)));
  EXPECT_LT(std::abs(root - std::log(2.0)), 1e-6);
}

TEST(FindRoot, AJumpIsNoRoot) {
  // A sign change by a jump (a corrector landing on two sheets): the bracket closes on it
  // with both ends' values far above its mean slope allows, and the search fails.
  const auto g = [](double s, double* value) {
    *value = s < 0.3 ? -1.0 - s : 1.0 + s;
    return true;
  };
  double root = NAN, bracket = NAN;
  bool extrapolated = false;
  EXPECT_FALSE(
      FindRoot(g, 0.0, -1.0, 1.0, 2.0, 1e-12, &root, &bracket, 0.0, kNever, &extrapolated));
  // It gives up once the bracket is so short that the values at its ends (1.3) exceed 1e4
  // times the mean slope (3) times its width: under 4.33e-5, around the jump.
  EXPECT_LE(std::abs(root - 0.3), bracket);
  EXPECT_LT(bracket, 1.3 / 3e4);
  // A failed evaluation fails the search.
  const auto failing = [](double, double*) { return false; };
  EXPECT_FALSE(
      FindRoot(failing, 0.0, -1.0, 1.0, 1.0, 1e-12, &root, &bracket, 0.0, kNever, &extrapolated));
}

}  // namespace
}  // namespace hertzcont
