// printf_string and parse_unsigned (app/text_format.cc).

#include "app/text_format.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

namespace seabed {
namespace {

TEST(PrintfString, FormatsShortAndLongTexts) {
  EXPECT_EQ(printf_string("%.3f s, %d runs, %s", 1.23456, 12, "ok"), "1.235 s, 12 runs, ok");
  EXPECT_EQ(printf_string("%s", ""), "");
  // Longer than the 256-byte buffer it tries first.
  const std::string long_text(1000, 'x');
  EXPECT_EQ(printf_string("<%s>", long_text.c_str()), "<" + long_text + ">");
}

TEST(ParseUnsigned, ReadsDigitsOnlyUpToItsBound) {
  EXPECT_EQ(parse_unsigned("0", 10), 0u);
  EXPECT_EQ(parse_unsigned("007", 10), 7u);
  EXPECT_EQ(parse_unsigned("999999", 999999), 999999u);
  EXPECT_EQ(parse_unsigned("1000000", 999999), std::nullopt);
  for (const char* bad : {"", "-1", "+1", " 1", "1 ", "1.0", "1e3", "0x10", "abc"})
    EXPECT_EQ(parse_unsigned(bad, 1000), std::nullopt) << bad;
}

TEST(ParseUnsigned, ANumberTooLargeFor64BitsIsNone) {
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(parse_unsigned("18446744073709551615", max), max);
  EXPECT_EQ(parse_unsigned("18446744073709551616", max), std::nullopt);
  EXPECT_EQ(parse_unsigned(std::string(100, '9'), max), std::nullopt);
}

}  // namespace
}  // namespace seabed
