// Result<T> (sim_server/util/result.hpp): a value or an Error, never both; the Error keeps the
// message a user reads and, where the checker knows them, the field, the value and the range.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "sim_server/app/message_validation.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {
namespace {

Result<int> half(int n) {
  if (n % 2 != 0) return Error{"n = " + std::to_string(n) + " must be even", "n", std::to_string(n), "even integers"};
  return n / 2;
}

TEST(Result, HoldsTheValueOrTheError) {
  const Result<int> four = half(8);
  ASSERT_TRUE(four.ok());
  EXPECT_TRUE(static_cast<bool>(four));
  EXPECT_EQ(*four, 4);
  EXPECT_EQ(four.if_error(), nullptr);

  const Result<int> odd = half(7);
  ASSERT_FALSE(odd.ok());
  EXPECT_EQ(odd.error().message, "n = 7 must be even");
  EXPECT_EQ(odd.error().field, "n");
  EXPECT_EQ(odd.error().value, "7");
  EXPECT_EQ(odd.error().range, "even integers");
  ASSERT_NE(odd.if_error(), nullptr);
  EXPECT_EQ(odd.if_error()->message, "n = 7 must be even");
}

TEST(Result, AStringValueIsNotAnError) {
  // A Result<std::string> built from text holds a value: only an Error is a failure.
  const Result<std::string> name = std::string("settle");
  ASSERT_TRUE(name.ok());
  EXPECT_EQ(*name, "settle");
  const Result<std::string> bad = error("manoeuvre \"a b\" is not allowed");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "manoeuvre \"a b\" is not allowed");
  EXPECT_TRUE(bad.error().field.empty());
}

TEST(Result, MovesAValueThatCannotBeCopied) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(42);
  ASSERT_TRUE(r.ok());
  std::unique_ptr<int> p = std::move(r).value();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(*p, 42);
}

TEST(Result, VoidIsOkOrCarriesTheError) {
  const Result<void> ok;
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.message(), "");
  const Result<void> failed = error("request_t.text is empty (expected a file path)");
  EXPECT_FALSE(failed.ok());
  EXPECT_EQ(failed.message(), "request_t.text is empty (expected a file path)");
}

TEST(Result, RangeErrorsOfMessageValidationNameFieldValueAndRange) {
  tunesim::input_t in;
  in.client_id = "c";
  in.seq = 1;
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 1.5;
  in.event_count = 0;
  const Result<void> r = app::validate_input(in);
  ASSERT_FALSE(r.ok());
  // The text users and tests read is unchanged; the parts are available separately.
  EXPECT_EQ(r.error().message, "input_t.throttle = 1.5 out of range [0, 1]");
  EXPECT_EQ(r.error().field, "input_t.throttle");
  EXPECT_EQ(r.error().value, "1.5");
  EXPECT_EQ(r.error().range, "[0, 1]");
  in.throttle = 1.0;
  EXPECT_TRUE(app::validate_input(in).ok());
}

}  // namespace
}  // namespace tunesim
