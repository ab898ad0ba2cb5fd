// The lexer of the omgidl parser: names (with ::), numbers, string literals, one-character
// punctuation; comments and preprocessor lines skipped; each token with its line.
#include "nodes.hpp"

#include <cctype>

namespace singularis::cdr {

std::vector<Token> tokenize(const std::string& s, std::size_t max_tokens) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  bool line_start = true;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
      line_start = true;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (line_start && c == '#') {  // preprocessor line: skipped
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    line_start = false;
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      const std::size_t end = s.find("*/", i + 2);
      if (end == std::string::npos) throw SchemaError("line " + std::to_string(line) + ": unterminated comment");
      for (std::size_t k = i; k < end; ++k)
        if (s[k] == '\n') ++line;
      i = end + 2;
      continue;
    }
    Token t;
    t.line = line;
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_' || (c == ':' && i + 1 < s.size() && s[i + 1] == ':')) {
      std::size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_' ||
                              (s[j] == ':' && j + 1 < s.size() && s[j + 1] == ':'))) {
        j += s[j] == ':' ? 2 : 1;
      }
      t.text = s.substr(i, j - i);
      i = j;
    } else if (std::isdigit(static_cast<unsigned char>(c))) {
      std::size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '.')) ++j;
      t.text = s.substr(i, j - i);
      t.number = true;
      i = j;
    } else if (c == '"') {
      std::size_t j = i + 1;
      while (j < s.size() && s[j] != '"') j += s[j] == '\\' ? 2 : 1;
      t.text = s.substr(i, j + 1 - i);
      i = j + 1;
    } else {
      t.text = std::string(1, c);
      ++i;
    }
    if (out.size() >= max_tokens)
      throw SchemaError("line " + std::to_string(line) + ": more than " + std::to_string(max_tokens) + " tokens");
    out.push_back(t);
  }
  return out;
}

}  // namespace singularis::cdr
