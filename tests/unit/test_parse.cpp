// The one strict number reader (flexlink/parse.hpp) that the loader, the CSV reader and the apps share.
#include <gtest/gtest.h>

#include <cmath>

#include "flexlink/error.hpp"
#include "flexlink/parse.hpp"

namespace flexlink {
namespace {

TEST(Parse, RealsAreTheWholeText) {
  EXPECT_EQ(parse_real("2.5").value, 2.5);
  EXPECT_EQ(parse_real("+2.5").value, 2.5);
  EXPECT_EQ(parse_real("-1e-3").value, -1e-3);
  EXPECT_EQ(parse_real(".5").status, NumberStatus::Ok);
  for (const char* bad : {" 2", "2 ", "2x", "0x10", "+-1", "++1", "+", "-", "1,5", "e3"})
    EXPECT_EQ(parse_real(bad).status, NumberStatus::NotANumber) << bad;
  EXPECT_EQ(parse_real("").status, NumberStatus::Empty);
  EXPECT_EQ(parse_real("1e999").status, NumberStatus::OutOfRange);
  EXPECT_EQ(parse_real("inf").status, NumberStatus::NotFinite);
  EXPECT_TRUE(std::isnan(parse_real("nan").value));
}

TEST(Parse, IntegersHaveNoPointOrExponent) {
  EXPECT_EQ(parse_integer("42").value, 42);
  EXPECT_EQ(parse_integer("+7").value, 7);
  EXPECT_EQ(parse_integer("-3").value, -3);
  for (const char* bad : {"2.5", "1e3", "inf", " 1", "0x1f", ""})
    EXPECT_NE(parse_integer(bad).status, NumberStatus::Ok) << bad;
  EXPECT_EQ(parse_integer("99999999999999999999").status, NumberStatus::OutOfRange);
}

TEST(Parse, OptionsSayWhatTheyExpect) {
  EXPECT_EQ(integer_option("--threads", "2", 1), 2);
  try {
    integer_option("--threads", "2.5", 1);
    FAIL() << "2.5 threads accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "option --threads: expected an integer >= 1, got '2.5'");
  }
  EXPECT_THROW(integer_option("--threads", "inf", 1), InputError);
  EXPECT_THROW(integer_option("--threads", "0", 1), InputError);
  EXPECT_EQ(real_option("--segment", "0.5", 0.05), 0.5);
  EXPECT_THROW(real_option("--segment", "inf", 0.05), InputError);
  EXPECT_THROW(real_option("--segment", "0.01", 0.05), InputError);
}

}  // namespace
}  // namespace flexlink
