// Shared helpers of the ASCII parsers: field parsing, sentence framing, calendar arithmetic.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sbnav/drivers/common/civil_time.hpp"
#include "sbnav/drivers/common/sentence_framer.hpp"
#include "sbnav/drivers/common/text.hpp"

namespace sbnav::drivers::common {
namespace {

TEST(Text, numbers_parse_only_when_the_whole_field_is_one) {
  std::int64_t i = 0;
  EXPECT_TRUE(parse_int("+12", i));
  EXPECT_EQ(i, 12);
  EXPECT_TRUE(parse_int("-0042", i));
  EXPECT_EQ(i, -42);
  for (const char* bad : {"", "+", "-", "1 ", "1.0", "0x1", "+-1", "99999999999999999999"}) {
    EXPECT_FALSE(parse_int(bad, i)) << bad;
  }
  double d = 0.0;
  EXPECT_TRUE(parse_double("-2.31", d));
  EXPECT_DOUBLE_EQ(d, -2.31);
  EXPECT_TRUE(parse_double("+.5", d));
  EXPECT_DOUBLE_EQ(d, 0.5);
  EXPECT_TRUE(parse_double("3.", d));
  EXPECT_DOUBLE_EQ(d, 3.0);
  for (const char* bad :
       {"", ".", "-", "+-1.0", "1e3", "nan", "inf", "1.2.3", " 1", "1,5", "0x10"}) {
    EXPECT_FALSE(parse_double(bad, d)) << bad;
  }
  std::uint64_t h = 0;
  EXPECT_TRUE(parse_hex("2aF", h));
  EXPECT_EQ(h, 0x2AFu);
  EXPECT_FALSE(parse_hex("g", h));
  EXPECT_EQ(trim("  a b\t "), "a b");
  std::string_view f[3];
  EXPECT_EQ(split("a,,b,c", ',', f, 3), 4u);
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[2], "b");
  EXPECT_EQ(split("", ',', f, 3), 1u);
}

struct Seen {
  std::string text;
  Fragment::Kind kind;
  bool interrupted, too_long, bad_bytes, unterminated;
};

std::vector<Seen> frame(std::string_view bytes, FramerConfig cfg, std::size_t chunk = 1) {
  SentenceFramer f(cfg);
  std::vector<Seen> out;
  const auto on = [&](const Fragment& x) {
    out.push_back(
        {std::string(x.text), x.kind, x.interrupted, x.too_long, x.bad_bytes, x.unterminated});
  };
  for (std::size_t i = 0; i < bytes.size(); i += chunk) f.feed(bytes.substr(i, chunk), on);
  f.flush(on);
  return out;
}

TEST(SentenceFramer, sentences_garbage_comments_and_flags) {
  FramerConfig cfg;
  cfg.max_length = 10;
  cfg.comment = '#';
  const std::string in =
      std::string("# a $comment\r\n$A*1$B\r\njunk$C\0D\r\n", 32) + "$0123456789ABC\n  \r\n$E";
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{3}, in.size()}) {
    const auto s = frame(in, cfg, chunk);
    ASSERT_EQ(s.size(), 6u);
    EXPECT_EQ(s[0].text, "$A*1");
    EXPECT_TRUE(s[0].interrupted);
    EXPECT_EQ(s[1].text, "$B");
    EXPECT_FALSE(s[1].interrupted);
    EXPECT_EQ(s[2].kind, Fragment::Kind::kGarbage);
    EXPECT_EQ(s[2].text, "junk");
    EXPECT_EQ(s[3].text, std::string("$C\0D", 4));
    EXPECT_TRUE(s[3].bad_bytes);
    EXPECT_TRUE(s[4].too_long);
    EXPECT_EQ(s[4].text, "$012345678");
    EXPECT_EQ(s[5].text, "$E");  // blank line in between: nothing
    EXPECT_TRUE(s[5].unterminated);
  }
}

TEST(CivilTime, days_and_dates_agree_across_leap_years_and_centuries) {
  EXPECT_EQ(days_from_civil({1970, 1, 1}), 0);
  EXPECT_EQ(days_from_civil({2000, 3, 1}), 11017);
  EXPECT_EQ(days_from_civil({1969, 12, 31}), -1);
  EXPECT_EQ(days_from_civil({2024, 5, 17}), 19860);
  EXPECT_FALSE(valid_date(2100, 2, 29));
  EXPECT_TRUE(valid_date(2000, 2, 29));
  for (std::int64_t day = -719162; day <= 2932896; day += 337) {  // 0001-01-01 .. 9999-12-31
    const CivilDate d = civil_from_days(day);
    ASSERT_TRUE(valid_date(d.year, d.month, d.day)) << day;
    ASSERT_EQ(days_from_civil(d), day);
  }
}

}  // namespace
}  // namespace sbnav::drivers::common
