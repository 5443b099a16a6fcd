#pragma once
// Internal to the host file layer: the exception that carries an Error from deep inside a
// reader to its public entry point, where it becomes a Result, and the JSON helpers that the
// JSON readers share. Never seen by callers.

#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include <nlohmann/json.hpp>

#include "irl/host/result.hpp"

namespace irl::host::detail {

/// Thrown inside the readers; caught by Guard.
class InputError : public std::exception {
 public:
  explicit InputError(Error error) : error_(std::move(error)) {}
  [[nodiscard]] const char* what() const noexcept override { return error_.problem.c_str(); }
  [[nodiscard]] const Error& error() const { return error_; }

 private:
  Error error_;
};

[[noreturn]] inline void Fail(std::string_view file, std::string location, std::string problem) {
  throw InputError(Error{std::string(file), std::move(location), std::move(problem)});
}

/// Runs `body` and turns whatever it throws into an Error about `file`.
template <class T, class Body>
Result<T> Guard(std::string_view file, Body&& body) {
  try {
    if constexpr (std::is_void_v<T>) {
      body();
      return Result<void>();
    } else {
      return Result<T>(body());
    }
  } catch (const InputError& e) {
    return e.error();
  } catch (const std::bad_alloc&) {
    return Error{std::string(file), "", "out of memory"};
  } catch (const std::exception& e) {
    return Error{std::string(file), "", std::string("unexpected error: ") + e.what()};
  } catch (...) {
    return Error{std::string(file), "", "unexpected error"};
  }
}

/// The shortest decimal text that reads back to the same double (nlohmann's number output);
/// "nan", "inf" or "-inf" for the values JSON cannot hold.
std::string FormatNumber(double value);

/// `text` without a leading UTF-8 byte order mark.
std::string_view StripByteOrderMark(std::string_view text);

/// True if `text` is empty or holds only spaces, tabs and line breaks.
bool IsBlank(std::string_view text);

// JSON access shared by the readers (defined in io_json.cpp); each throws InputError naming
// `name` and the JSON path.

/// Parses JSON text; rejects empty input, syntax errors (with line and column) and repeated keys.
nlohmann::json ParseJsonText(std::string_view text, std::string_view name);
/// A short rendering of a value for "found ..." in messages.
std::string DescribeJson(const nlohmann::json& value);
/// A key of the input for a location in messages: control characters escaped as \u00XX, at
/// most 40 bytes of it (then "...").
std::string JsonKeyText(std::string_view key);
/// An integer (a JSON integer, or a number with an integral value).
std::int64_t JsonInteger(const nlohmann::json& value, std::string_view name, const std::string& path,
                         std::string_view what);
/// A finite number.
double JsonNumber(const nlohmann::json& value, std::string_view name, const std::string& path,
                  std::string_view what);
/// An integer in [0, count); the message names `what` and says how many `plural` there are.
std::int32_t JsonIndex(const nlohmann::json& value, std::string_view name, const std::string& path,
                       std::string_view what, std::int64_t count, std::string_view plural);

/// "path[index]", a JSON path in messages.
inline std::string At(std::string_view path, std::size_t index) {
  return std::string(path) + "[" + std::to_string(index) + "]";
}

/// The member `key` of `root`; a missing one fails naming the key and what it is for (`hint`).
inline const nlohmann::json& Require(const nlohmann::json& root, std::string_view key, std::string_view name,
                                     std::string_view hint) {
  const auto it = root.find(key);
  if (it == root.end()) Fail(name, "", "missing required key \"" + std::string(key) + "\" (" + std::string(hint) + ")");
  return *it;
}

/// `value` if it is an array; otherwise fails at `path`.
inline const nlohmann::json& RequireArray(const nlohmann::json& value, std::string_view name, const std::string& path) {
  if (!value.is_array()) Fail(name, path, "must be an array, found " + DescribeJson(value));
  return value;
}

}  // namespace irl::host::detail
