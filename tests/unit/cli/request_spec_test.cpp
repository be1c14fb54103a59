// The CLI's field parsers: each error reads "field = value ..." and carries the field, the value
// as typed and the allowed range, so a caller can show them apart.
#include <gtest/gtest.h>

#include "clients/cli/request_spec.hpp"

namespace tunesim::cli {
namespace {

TEST(RequestSpecFields, IntegersInRangePassOthersNameFieldValueRange) {
  auto ok = parse_int_field("tick", "42", 0, 100);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(*ok, 42);
  const auto high = parse_int_field("tick", "101", 0, 100);
  ASSERT_FALSE(high.ok());
  EXPECT_EQ(high.error().message, "tick = 101 out of range [0, 100]");
  EXPECT_EQ(high.error().field, "tick");
  EXPECT_EQ(high.error().value, "101");
  EXPECT_EQ(high.error().range, "[0, 100]");
  const auto word = parse_int_field("tick", "ten", 0, 100);
  ASSERT_FALSE(word.ok());
  EXPECT_EQ(word.error().message, "tick = 'ten' is not an integer (allowed range [0, 100])");
}

TEST(RequestSpecFields, NumbersAndFactorsAreChecked) {
  EXPECT_FALSE(parse_double_field("factor", "inf").ok());
  EXPECT_EQ(parse_double_field("factor", "x").error().message, "factor = 'x' is not a number");
  EXPECT_TRUE(check_factor(1.0).ok());
  // The schema's range is [0.01, 100]: 200 is outside it.
  const auto fast = check_factor(200);
  ASSERT_FALSE(fast.ok());
  EXPECT_EQ(fast.error().message, "factor = 200 out of range [0.01, 100]");
  EXPECT_EQ(fast.error().range, "[0.01, 100]");
  EXPECT_FALSE(check_step_count(0).ok());
  EXPECT_TRUE(check_step_count(1).ok());
}

TEST(RequestSpecFields, KeyValuePairsAndFiles) {
  auto joined = join_key_values({"a=1", "b=2"});
  ASSERT_TRUE(joined.ok());
  EXPECT_EQ(*joined, "a=1\nb=2");
  EXPECT_EQ(join_key_values({"a"}).error().value, "a");
  const auto missing = read_text_file("/nonexistent_dir_for_tunesim/x.toml");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "file = '/nonexistent_dir_for_tunesim/x.toml' cannot be read");
}

}  // namespace
}  // namespace tunesim::cli
