#include "hertzcont/core/check.h"
#include "hertzcont/core/types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace hertzcont {
namespace {

TEST(FormatValue, RoundTripsAndStaysShort) {
  for (double x : {0.1, 1.0 / 3.0, -1.5, 1e-300, 208.0, 0.98339331036}) {
    EXPECT_EQ(std::strtod(FormatValue(x).c_str(), nullptr), x);
  }
  EXPECT_EQ(FormatValue(0.1), "0.1");
  EXPECT_EQ(FormatValue(-1.5), "-1.5");
}

TEST(CheckField, MessageNamesFieldValueAndRule) {
  std::string why;
  EXPECT_TRUE(CheckField(true, "zeta", 1.0, "be >= 0", &why));
  EXPECT_TRUE(why.empty());
  EXPECT_FALSE(CheckField(false, "zeta", -0.25, "be >= 0", &why));
  EXPECT_EQ(why, "zeta = -0.25 must be >= 0");
}

TEST(RequireArgument, ThrowsInvalidArgument) {
  EXPECT_NO_THROW(RequireArgument(true, "fine"));
  EXPECT_THROW(RequireArgument(false, "bad"), std::invalid_argument);
}

}  // namespace
}  // namespace hertzcont

namespace hertzcont {
namespace {

TEST(AllFinite, IsFalseExactlyForInfinitiesAndNaNs) {
  Matrix m = Matrix::Constant(5, 7, 1e308);  // finite, though its sum would overflow
  m(2, 3) = -0.0;
  EXPECT_TRUE(AllFinite(m));
  EXPECT_TRUE(AllFinite(Vector()));
  m(4, 6) = INFINITY;
  EXPECT_FALSE(AllFinite(m));
  m(4, 6) = -INFINITY;
  EXPECT_FALSE(AllFinite(m));
  m(4, 6) = NAN;
  EXPECT_FALSE(AllFinite(m));
  Vector v = Vector::Ones(9);
  v[8] = NAN;
  EXPECT_FALSE(AllFinite(v.head(9)));
  EXPECT_TRUE(AllFinite(v.head(8)));
}

}  // namespace
}  // namespace hertzcont
