// TextBuffer: the reports of targets without printf.

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "irl/core/text.hpp"

namespace irl {
namespace {

std::string Fixed(double value, int decimals) {
  TextBuffer<64> text;
  text.AppendFixed(value, decimals);
  return text.c_str();
}

TEST(TextBuffer, FixedPointRoundsToTheDecimalsAsked) {
  EXPECT_EQ(Fixed(0.5, 9), "0.500000000");
  EXPECT_EQ(Fixed(-0.125, 3), "-0.125");
  EXPECT_EQ(Fixed(2.5, 0), "3");
  EXPECT_EQ(Fixed(7.0, -2), "7");
  EXPECT_EQ(Fixed(1.0 / 3.0, 12), "0.333333333");  // at most 9 decimals
  EXPECT_EQ(Fixed(std::numeric_limits<double>::quiet_NaN(), 3), "nan");
  EXPECT_EQ(Fixed(-std::numeric_limits<double>::infinity(), 3), "-inf");
  EXPECT_EQ(Fixed(2e18, 3), "inf");
}

TEST(TextBuffer, LargeValuesKeepTheirIntegerPartAndLoseDecimals) {
  // 3e10 with 9 decimals is 3e19, past 64 bits: the conversion would be undefined, so the value
  // keeps the 8 decimals that fit.
  EXPECT_EQ(Fixed(3e10, 9), "30000000000.00000000");
  // 1.2e11 keeps 8 decimals (1.2e19 fits); at that magnitude a double's last digits are noise.
  const std::string large = Fixed(-123456789012.25, 9);
  EXPECT_EQ(large.substr(0, 16), "-123456789012.25");
  EXPECT_EQ(large.size(), std::string("-123456789012.").size() + 8);
  EXPECT_EQ(Fixed(1e18, 2), "1000000000000000000.0");
  EXPECT_EQ(Fixed(1.5e18, 2), "inf");
}

}  // namespace
}  // namespace irl
