#pragma once
// The one error type of every boundary (messages, files, requests): Result<T> holds either the
// value or an Error whose message names the field, the value and the allowed range, e.g.
// "input_t.throttle = 1.5 out of range [0, 1]". Like C++23's std::expected<T, Error> (which
// clang 14 cannot compile from libstdc++ 12), reduced to what the project uses. Header-only and
// dependency-free, so every module may include it (sim_server/util is a leaf).
//
// Used at every boundary: messages (schema check and decode, decode_message, the DDS sample
// codec, validation, Bus::publish / start, the transports' open()), requests and clients
// (TuningService, the daemon's init / start, the CLI Client and parsers), files (TOML readers,
// DataDir, the replay file and journal, snapshots, MCAP, PNG), processes and libraries (the
// renderer process, GL set-up, gnuplot, run_manoeuvre). README "Errors at the boundaries".
#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace tunesim {

struct Error {
  std::string message;  // the whole text a user reads (file, field, value, allowed range)
  std::string field;    // the field or key it is about, when there is one ("input_t.throttle")
  std::string value;    // the offending value as text ("1.5"), when there is one
  std::string range;    // what is allowed ("[0, 1]"), when there is one
};

// An Error from a message alone (the message already names field, value and range).
inline Error error(std::string message) { return Error{std::move(message), {}, {}, {}}; }

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}   // NOLINT: implicit, like expected
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { assert(ok()); return std::get<0>(v_); }
  const T& value() const& { assert(ok()); return std::get<0>(v_); }
  T&& value() && { assert(ok()); return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  const Error& error() const { assert(!ok()); return std::get<1>(v_); }
  // The Error, or null on success: `if (auto* e = r.if_error()) return e->message;`. Not on a
  // temporary (`f().if_error()` would point into it once the statement ends).
  const Error* if_error() const& { return ok() ? nullptr : &std::get<1>(v_); }
  const Error* if_error() const&& = delete;

 private:
  std::variant<T, Error> v_;
};

// Success without a value, or the Error.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : e_(std::move(error)) {}  // NOLINT
  bool ok() const { return !e_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { assert(!ok()); return *e_; }
  const Error* if_error() const& { return e_ ? &*e_ : nullptr; }
  const Error* if_error() const&& = delete;
  // The message, empty on success (for replies and logs that carry "" for ok).
  std::string message() const { return e_ ? e_->message : std::string(); }

 private:
  std::optional<Error> e_;
};

}  // namespace tunesim
