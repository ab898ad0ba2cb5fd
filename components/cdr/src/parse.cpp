// Parsing omgidl text into Schema::Impl (see omgidl.hpp for what is accepted).
#include "nodes.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>

namespace singularis::cdr {

namespace {

const std::map<std::string, Prim>& primitiveNames() {
  static const std::map<std::string, Prim> m = {
      {"boolean", Prim::kBool},      {"octet", Prim::kOctet},           {"char", Prim::kChar},
      {"int8", Prim::kInt8},         {"uint8", Prim::kUint8},           {"short", Prim::kInt16},
      {"int16", Prim::kInt16},       {"unsigned short", Prim::kUint16}, {"uint16", Prim::kUint16},
      {"long", Prim::kInt32},        {"int32", Prim::kInt32},           {"unsigned long", Prim::kUint32},
      {"uint32", Prim::kUint32},     {"long long", Prim::kInt64},       {"int64", Prim::kInt64},
      {"unsigned long long", Prim::kUint64}, {"uint64", Prim::kUint64}, {"float", Prim::kFloat},
      {"double", Prim::kDouble},     {"string", Prim::kString}};
  return m;
}

// A recursive-descent parser that fills a SchemaData.
class Parser {
 public:
  Parser(SchemaData& out, const std::string& idl, const Limits& limits)
      : nodes(out.nodes), types(out.types), consts(out.consts), prims(out.prims), limits_(limits),
        tok(tokenize(idl, limits.max_tokens)) {}
  void run() {
    while (pos < tok.size()) definition();
  }

 private:
  std::vector<std::unique_ptr<TypeNode>>& nodes;
  std::map<std::string, const TypeNode*>& types;
  std::map<std::string, std::int64_t>& consts;
  std::map<Prim, const TypeNode*>& prims;
  const Limits limits_;

  std::vector<Token> tok;
  int depth_ = 0;  // modules and sequences open around the current position
  std::size_t pos = 0;
  std::vector<std::string> scope;


  [[noreturn]] void fail(const std::string& what) const {
    const int line = pos < tok.size() ? tok[pos].line : (tok.empty() ? 0 : tok.back().line);
    throw SchemaError("line " + std::to_string(line) + ": " + what +
                      (pos < tok.size() ? " (at '" + tok[pos].text + "')" : " (at the end)"));
  }
  bool at(const char* s) const { return pos < tok.size() && tok[pos].text == s; }
  bool accept(const char* s) {
    if (!at(s)) return false;
    ++pos;
    return true;
  }
  void expect(const char* s) {
    if (!accept(s)) fail(std::string("expected '") + s + "'");
  }
  std::string identifier() {
    if (pos >= tok.size() || tok[pos].number || !(std::isalpha(static_cast<unsigned char>(tok[pos].text[0])) ||
                                                   tok[pos].text[0] == '_' || tok[pos].text[0] == ':'))
      fail("expected a name");
    return tok[pos++].text;
  }
  std::string scoped(const std::string& name) const {
    std::string s;
    for (const std::string& m : scope) s += m + "::";
    return s + name;
  }
  // Looks a name up from the current scope outwards.
  template <class Map>
  auto lookup(const Map& map, const std::string& name) const -> decltype(&map.begin()->second) {
    if (name.rfind("::", 0) == 0) {
      auto it = map.find(name.substr(2));
      return it == map.end() ? nullptr : &it->second;
    }
    for (std::size_t n = scope.size() + 1; n-- > 0;) {
      std::string s;
      for (std::size_t k = 0; k < n; ++k) s += scope[k] + "::";
      auto it = map.find(s + name);
      if (it != map.end()) return &it->second;
    }
    return nullptr;
  }
  const TypeNode* node(std::unique_ptr<TypeNode> n) {
    nodes.push_back(std::move(n));
    return nodes.back().get();
  }
  const TypeNode* primitive(Prim p) {
    auto it = prims.find(p);
    if (it != prims.end()) return it->second;
    auto n = std::make_unique<TypeNode>();
    n->prim = p;
    return prims[p] = node(std::move(n));
  }

  // Annotations before a definition or member: their names, lower case, with the argument of
  // @extensibility(KIND) as "extensibility:kind". Arguments of the others are skipped.
  std::vector<std::string> annotations() {
    std::vector<std::string> out;
    while (accept("@")) {
      std::string name = identifier();
      for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (accept("(")) {
        if (name == "extensibility" && pos < tok.size()) {
          std::string kind = tok[pos].text;
          for (char& ch : kind) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
          name += ":" + kind;
        }
        int depth = 1;
        while (pos < tok.size() && depth > 0) {
          if (tok[pos].text == "(") ++depth;
          if (tok[pos].text == ")") --depth;
          ++pos;
        }
        if (depth > 0) fail("expected ')' closing @" + name);
      }
      out.push_back(name);
    }
    return out;
  }
  static bool has(const std::vector<std::string>& notes, const char* name) {
    for (const std::string& n : notes)
      if (n == name) return true;
    return false;
  }
  // Fast DDS 2.9 writes plain XCDR1, which is the encoding of final types only: an appendable or
  // mutable struct (XCDR2 delimiters, parameter lists) is refused rather than misdecoded.
  void requireFinal(const std::vector<std::string>& notes, const std::string& name, int line) const {
    for (const char* kind : {"appendable", "mutable"})
      if (has(notes, kind) || has(notes, (std::string("extensibility:") + kind).c_str()))
        throw SchemaError("line " + std::to_string(line) + ": struct '" + name + "' is @" + kind +
                          ": only @final structs are decoded (Fast DDS 2.9 writes XCDR1, the encoding of final types)");
  }
  void memberAnnotations() {
    const std::size_t at_pos = pos;
    const std::vector<std::string> notes = annotations();
    for (const char* refused : {"optional", "external"})
      if (has(notes, refused)) {
        pos = at_pos;
        fail(std::string("@") + refused + " members are not supported (XCDR1 final members only)");
      }
  }

  // Nesting (modules, sequences, parenthesised expressions) deeper than the limit is refused
  // before the recursion that parses it goes on.
  struct Nest {
    Parser& p;
    explicit Nest(Parser& parser) : p(parser) {
      if (++p.depth_ > p.limits_.max_depth)
        p.fail("nested deeper than " + std::to_string(p.limits_.max_depth) + " levels");
    }
    ~Nest() { --p.depth_; }
  };
  std::int64_t checked(bool overflow, std::int64_t v) {
    if (overflow) fail("the value of the expression does not fit in 64 bits");
    return v;
  }

  // Integer expressions: literals, consts, + - * / % << >> ( ) and unary -, checked for overflow.
  std::int64_t primary() {
    if (accept("(")) {
      const Nest nest(*this);
      const std::int64_t v = expression();
      expect(")");
      return v;
    }
    if (accept("-")) {
      const Nest nest(*this);
      const std::int64_t v = primary();
      std::int64_t r = 0;
      const bool overflow = __builtin_sub_overflow(std::int64_t{0}, v, &r);
      return checked(overflow, r);
    }
    if (accept("+")) {
      const Nest nest(*this);
      return primary();
    }
    if (pos < tok.size() && tok[pos].number) {
      const std::string t = tok[pos++].text;
      try {
        std::size_t used = 0;
        const std::int64_t v = std::stoll(t, &used, 0);
        std::size_t k = used;
        while (k < t.size() && (t[k] == 'l' || t[k] == 'L' || t[k] == 'u' || t[k] == 'U')) ++k;
        if (k != t.size()) throw std::invalid_argument(t);
        return v;
      } catch (const std::exception&) {
        --pos;
        fail("expected an integer");
      }
    }
    const std::string name = identifier();
    if (name == "TRUE") return 1;
    if (name == "FALSE") return 0;
    const std::int64_t* v = lookup(consts, name);
    if (v == nullptr) {
      --pos;
      fail("unknown constant '" + name + "'");
    }
    return *v;
  }
  std::int64_t term() {
    std::int64_t v = primary();
    for (;;) {
      if (accept("*")) {
        const std::int64_t f = primary();
        std::int64_t r = 0;
        const bool overflow = __builtin_mul_overflow(v, f, &r);
        v = checked(overflow, r);
      } else if (accept("/") || accept("%")) {
        const bool mod = tok[pos - 1].text == "%";
        const std::int64_t d = primary();
        if (d == 0) fail("division by zero");
        if (d == -1 && v == INT64_MIN) fail("the value of the expression does not fit in 64 bits");
        v = mod ? v % d : v / d;
      } else return v;
    }
  }
  std::int64_t expression() {
    std::int64_t v = term();
    for (;;) {
      if (accept("+")) {
        const std::int64_t t = term();
        std::int64_t r = 0;
        const bool overflow = __builtin_add_overflow(v, t, &r);
        v = checked(overflow, r);
      } else if (accept("-")) {
        const std::int64_t t = term();
        std::int64_t r = 0;
        const bool overflow = __builtin_sub_overflow(v, t, &r);
        v = checked(overflow, r);
      } else if (at("<") && pos + 1 < tok.size() && tok[pos + 1].text == "<") {
        pos += 2;
        const std::int64_t n = term();
        if (n < 0 || n > 62 || v < 0 || (v >> (62 - n)) != 0) fail("the value of the expression does not fit in 64 bits");
        v <<= n;
      } else if (at(">") && pos + 1 < tok.size() && tok[pos + 1].text == ">") {
        pos += 2;
        const std::int64_t n = term();
        if (n < 0 || n > 63) fail("shift by " + std::to_string(n) + " bits");
        v >>= n;
      } else return v;
    }
  }

  // A bound (of a string or sequence): a positive integer expression.
  std::int64_t bound() {
    const std::int64_t b = expression();
    if (b <= 0) fail("a bound must be positive");
    return b;
  }

  // A type specification (no array dimensions).
  const TypeNode* typeSpec() {
    if (accept("sequence")) {
      const Nest nest(*this);
      expect("<");
      const TypeNode* element = typeSpec();
      std::int64_t b = 0;
      if (accept(",")) b = bound();
      expect(">");
      auto n = std::make_unique<TypeNode>();
      n->kind = TypeNode::Kind::kSequence;
      n->element = element;
      n->bound = b;
      n->depth = element->depth;
      return node(std::move(n));
    }
    std::string name = identifier();
    if (name == "unsigned") name += " " + identifier();
    if (name == "long" && at("long")) name += " " + identifier();
    if (name == "unsigned long" && at("long")) name += " " + identifier();
    if (name == "long" && at("double")) fail("long double is not supported");
    auto p = primitiveNames().find(name);
    if (p != primitiveNames().end()) {
      if (p->second == Prim::kString && accept("<")) {
        auto n = std::make_unique<TypeNode>();
        n->prim = Prim::kString;
        n->bound = bound();
        expect(">");
        return node(std::move(n));
      }
      return primitive(p->second);
    }
    if (name == "wstring" || name == "wchar") fail("wide characters are not supported");
    const TypeNode* const* t = lookup(types, name);
    if (t == nullptr) {
      --pos;
      fail("unknown type '" + name + "'");
    }
    return *t;
  }

  const TypeNode* withDims(const TypeNode* t) {
    std::vector<std::int64_t> dims;
    std::int64_t elements = 1;
    while (accept("[")) {
      const std::int64_t d = expression();
      if (d <= 0) fail("array dimension must be positive");
      if (__builtin_mul_overflow(elements, d, &elements) || elements > limits_.max_array_elements)
        fail("an array of more than " + std::to_string(limits_.max_array_elements) + " elements");
      dims.push_back(d);
      expect("]");
    }
    if (dims.empty()) return t;
    auto n = std::make_unique<TypeNode>();
    n->kind = TypeNode::Kind::kArray;
    n->element = t;
    n->dims = dims;
    n->depth = t->depth;
    return node(std::move(n));
  }

  void definition() {
    const std::vector<std::string> notes = annotations();
    if (accept("module")) {
      const Nest nest(*this);
      scope.push_back(identifier());
      expect("{");
      while (!accept("}")) {
        if (pos >= tok.size()) fail("expected '}' closing module '" + scope.back() + "'");
        definition();
      }
      scope.pop_back();
      accept(";");
      return;
    }
    if (accept("const")) {
      typeSpec();
      const std::string name = identifier();
      expect("=");
      if (pos < tok.size() && tok[pos].text[0] == '"') {
        ++pos;  // string constants are not used by sizes
      } else {
        consts[scoped(name)] = expression();
      }
      expect(";");
      return;
    }
    if (accept("struct")) {
      const int line = tok[pos - 1].line;
      const std::string name = identifier();
      if (accept(";")) return;  // forward declaration
      requireFinal(notes, name, line);
      auto n = std::make_unique<TypeNode>();
      n->kind = TypeNode::Kind::kStruct;
      n->name = scoped(name);
      TypeNode* s = n.get();
      s->depth = 1;
      if (accept(":")) fail("struct inheritance is not supported");
      expect("{");
      while (!accept("}")) {
        if (pos >= tok.size()) fail("expected '}' closing struct '" + name + "'");
        memberAnnotations();
        const TypeNode* t = typeSpec();
        do {
          memberAnnotations();
          Member m;
          m.name = identifier();
          m.type = withDims(t);
          s->members.push_back(m);
          s->depth = std::max(s->depth, m.type->depth + 1);
        } while (accept(","));
        expect(";");
      }
      if (s->members.empty()) {
        --pos;
        fail("struct '" + name + "' has no members");
      }
      if (s->depth > limits_.max_depth)
        fail("struct '" + name + "' nests structs deeper than " + std::to_string(limits_.max_depth) + " levels");
      expect(";");
      types[s->name] = node(std::move(n));
      return;
    }
    if (accept("enum")) {
      const std::string name = identifier();
      auto n = std::make_unique<TypeNode>();
      n->kind = TypeNode::Kind::kEnum;
      n->name = scoped(name);
      expect("{");
      std::uint32_t next = 0;
      do {
        annotations();
        if (at("}")) break;
        const std::string e = identifier();
        n->enumerators[next] = e;
        consts[scoped(e)] = next;
        ++next;
      } while (accept(","));
      expect("}");
      expect(";");
      const std::string full = n->name;  // n is moved from on the right-hand side below
      types[full] = node(std::move(n));
      return;
    }
    if (accept("typedef")) {
      const TypeNode* t = typeSpec();
      const std::string name = identifier();
      types[scoped(name)] = withDims(t);
      expect(";");
      return;
    }
    if (at("union")) fail("unions are not supported");
    fail("expected module, const, struct, enum or typedef");
  }
};

}  // namespace

Schema::Schema(const std::string& idl, const Limits& limits) : impl_(std::make_unique<Impl>()) {
  if (idl.size() > limits.max_text)
    throw SchemaError("the IDL text is " + std::to_string(idl.size()) + " bytes, more than the " +
                      std::to_string(limits.max_text) + " accepted");
  Parser(*impl_, idl, limits).run();
}
Schema::~Schema() = default;
Schema::Schema(Schema&&) noexcept = default;
Schema& Schema::operator=(Schema&&) noexcept = default;

bool Schema::hasStruct(const std::string& name) const {
  auto it = impl_->types.find(withoutRoot(name));
  return it != impl_->types.end() && it->second->kind == TypeNode::Kind::kStruct;
}

const TypeNode& structNode(const SchemaData& s, const std::string& type) {
  auto it = s.types.find(withoutRoot(type));
  if (it == s.types.end() || it->second->kind != TypeNode::Kind::kStruct)
    throw SchemaError("no struct '" + type + "' in the schema");
  return *it->second;
}

std::vector<std::string> Schema::memberNames(const std::string& type) const {
  std::vector<std::string> out;
  for (const Member& m : structNode(*impl_, type).members) out.push_back(m.name);
  return out;
}

std::int64_t Schema::constant(const std::string& name) const {
  auto it = impl_->consts.find(withoutRoot(name));
  if (it == impl_->consts.end()) throw SchemaError("no constant '" + name + "'");
  return it->second;
}

}  // namespace singularis::cdr
