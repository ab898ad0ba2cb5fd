#include "json_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace singularis::framework::detail {

const JsonValue* JsonValue::find(std::string_view key) const {
  for (const auto& [k, v] : members)
    if (k == key) return &v;
  return nullptr;
}

const char* describe(JsonValue::Type type) {
  switch (type) {
    case JsonValue::Type::kNull:
      return "null";
    case JsonValue::Type::kBool:
      return "a boolean";
    case JsonValue::Type::kNumber:
      return "a number";
    case JsonValue::Type::kString:
      return "a string";
    case JsonValue::Type::kArray:
      return "an array";
    case JsonValue::Type::kObject:
      return "an object";
  }
  return "?";
}

namespace {

class Reader {
 public:
  Reader(std::string_view text, int max_depth) : s_(text), max_depth_(max_depth) {}

  JsonValue document() {
    skipSpace();
    JsonValue v = value(0);
    skipSpace();
    if (at_ != s_.size()) fail("expected the end of the document after its value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw JsonSyntaxError(line_, column(), what); }
  int column() const { return static_cast<int>(at_ - line_start_) + 1; }
  bool more() const { return at_ < s_.size(); }
  char peek() const { return s_[at_]; }
  void advance() {
    if (s_[at_] == '\n') {
      ++line_;
      line_start_ = at_ + 1;
    }
    ++at_;
  }
  void skipSpace() {
    while (more() && (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r')) advance();
  }
  void expectWord(std::string_view word) {
    if (s_.substr(at_, word.size()) != word) fail("expected a value (an object, array, string, number, true, false or null)");
    at_ += word.size();
  }

  JsonValue value(int depth) {
    if (!more()) fail("expected a value, found the end of the document");
    JsonValue v;
    v.line = line_;
    v.column = column();
    switch (peek()) {
      case '{':
        object(v, depth + 1);
        break;
      case '[':
        array(v, depth + 1);
        break;
      case '"':
        v.type = JsonValue::Type::kString;
        v.text = string();
        break;
      case 't':
        expectWord("true");
        v.type = JsonValue::Type::kBool;
        v.boolean = true;
        break;
      case 'f':
        expectWord("false");
        v.type = JsonValue::Type::kBool;
        break;
      case 'n':
        expectWord("null");
        break;
      default:
        if (peek() == '-' || (peek() >= '0' && peek() <= '9')) {
          number(v);
          break;
        }
        fail("expected a value (an object, array, string, number, true, false or null)");
    }
    return v;
  }

  void object(JsonValue& v, int depth) {
    if (depth > max_depth_) fail("nested deeper than " + std::to_string(max_depth_) + " arrays and objects");
    v.type = JsonValue::Type::kObject;
    advance();  // '{'
    skipSpace();
    if (more() && peek() == '}') {
      advance();
      return;
    }
    while (true) {
      skipSpace();
      if (!more() || peek() != '"') fail("expected a key (a string) in an object");
      std::string key = string();
      if (v.find(key) != nullptr) fail("a key appears twice in one object: '" + key + "'");
      skipSpace();
      if (!more() || peek() != ':') fail("expected ':' after the key '" + key + "'");
      advance();
      skipSpace();
      JsonValue member = value(depth);
      v.members.emplace_back(std::move(key), std::move(member));
      skipSpace();
      if (more() && peek() == ',') {
        advance();
        continue;
      }
      if (more() && peek() == '}') {
        advance();
        return;
      }
      fail("expected ',' or '}' after a member of an object");
    }
  }

  void array(JsonValue& v, int depth) {
    if (depth > max_depth_) fail("nested deeper than " + std::to_string(max_depth_) + " arrays and objects");
    v.type = JsonValue::Type::kArray;
    advance();  // '['
    skipSpace();
    if (more() && peek() == ']') {
      advance();
      return;
    }
    while (true) {
      skipSpace();
      v.items.push_back(value(depth));
      skipSpace();
      if (more() && peek() == ',') {
        advance();
        continue;
      }
      if (more() && peek() == ']') {
        advance();
        return;
      }
      fail("expected ',' or ']' after an element of an array");
    }
  }

  unsigned hex4() {
    unsigned u = 0;
    for (int i = 0; i < 4; ++i) {
      if (!more()) fail("expected four hexadecimal digits after \\u");
      const char c = peek();
      u <<= 4;
      if (c >= '0' && c <= '9')
        u |= static_cast<unsigned>(c - '0');
      else if (c >= 'a' && c <= 'f')
        u |= static_cast<unsigned>(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F')
        u |= static_cast<unsigned>(c - 'A' + 10);
      else
        fail("expected four hexadecimal digits after \\u");
      advance();
    }
    return u;
  }

  static void appendUtf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string string() {
    advance();  // '"'
    std::string out;
    while (true) {
      if (!more()) fail("a string is not closed (expected '\"')");
      const char c = peek();
      if (c == '"') {
        advance();
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) fail("a control character inside a string (write it as an escape)");
      if (c != '\\') {
        out += c;
        advance();
        continue;
      }
      advance();
      if (!more()) fail("a string is not closed (expected '\"')");
      const char e = peek();
      advance();
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            if (s_.substr(at_, 2) != "\\u") fail("a UTF-16 high surrogate without its low surrogate");
            at_ += 2;
            const unsigned low = hex4();
            if (low < 0xDC00 || low > 0xDFFF) fail("a UTF-16 high surrogate without its low surrogate");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            fail("a UTF-16 low surrogate without its high surrogate");
          }
          appendUtf8(out, cp);
          break;
        }
        default:
          fail(std::string("an unknown escape '\\") + e + "' in a string");
      }
    }
  }

  void number(JsonValue& v) {
    const std::size_t start = at_;
    bool integral = true;
    if (peek() == '-') advance();
    if (!more() || !(peek() >= '0' && peek() <= '9')) fail("expected a digit in a number");
    if (peek() == '0') {
      advance();
      if (more() && peek() >= '0' && peek() <= '9') fail("a number with a leading zero");
    } else {
      while (more() && peek() >= '0' && peek() <= '9') advance();
    }
    if (more() && peek() == '.') {
      integral = false;
      advance();
      if (!more() || !(peek() >= '0' && peek() <= '9')) fail("expected a digit after the decimal point");
      while (more() && peek() >= '0' && peek() <= '9') advance();
    }
    if (more() && (peek() == 'e' || peek() == 'E')) {
      integral = false;
      advance();
      if (more() && (peek() == '+' || peek() == '-')) advance();
      if (!more() || !(peek() >= '0' && peek() <= '9')) fail("expected a digit in the exponent");
      while (more() && peek() >= '0' && peek() <= '9') advance();
    }
    const std::string t(s_.substr(start, at_ - start));
    v.type = JsonValue::Type::kNumber;
    errno = 0;
    v.number = std::strtod(t.c_str(), nullptr);
    if (!std::isfinite(v.number)) fail("a number too large for a double: " + t);
    if (integral) {
      errno = 0;
      const long long i = std::strtoll(t.c_str(), nullptr, 10);
      if (errno != ERANGE) {
        v.integer = true;
        v.int_value = i;
      }
    }
  }

  std::string_view s_;
  int max_depth_;
  std::size_t at_ = 0;
  int line_ = 1;
  std::size_t line_start_ = 0;
};

}  // namespace

JsonValue parseJson(std::string_view text, int max_depth) { return Reader(text, max_depth).document(); }

}  // namespace singularis::framework::detail
