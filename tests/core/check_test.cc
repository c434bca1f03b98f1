#include "hertzcont/core/check.h"

#include <gtest/gtest.h>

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
