// A strict JSON reader (RFC 8259) that remembers where each value is (line and column), for
// messages that name the line of a field: a plugin manifest's. Internal to the framework.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace singularis::framework::detail {

struct JsonValue {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  int line = 0, column = 0;  // 1-based: where the value starts
  bool boolean = false;
  double number = 0.0;
  // A number written without fraction or exponent that fits an int64.
  bool integer = false;
  std::int64_t int_value = 0;
  std::string text;                                         // a string's value (UTF-8)
  std::vector<JsonValue> items;                             // an array's
  std::vector<std::pair<std::string, JsonValue>> members;  // an object's, in order (no key twice)

  const JsonValue* find(std::string_view key) const;
};

// "null", "a boolean", "a number", "a string", "an array", "an object".
const char* describe(JsonValue::Type type);

class JsonSyntaxError : public std::runtime_error {
 public:
  JsonSyntaxError(int line, int column, const std::string& what)
      : std::runtime_error(what), line_(line), column_(column) {}
  int line() const noexcept { return line_; }
  int column() const noexcept { return column_; }

 private:
  int line_, column_;
};

// One JSON value with nothing but whitespace around it. Nesting deeper than `max_depth` arrays
// and objects is refused, so that no input can exhaust the stack. Throws JsonSyntaxError naming
// what was expected ("expected ',' or '}' after a member", "a key appears twice: 'x'").
JsonValue parseJson(std::string_view text, int max_depth = 32);

}  // namespace singularis::framework::detail
