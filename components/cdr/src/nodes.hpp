// The parsed form of an omgidl schema (private to singularis_cdr): what parse.cpp builds and
// decode.cpp, encode.cpp and size.cpp walk.
#pragma once

#include "singularis/cdr/omgidl.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace singularis::cdr {

enum class Prim { kNone, kBool, kOctet, kChar, kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64, kFloat, kDouble, kString };

struct Member;

// A type: a primitive (or string), a struct, an enum, a sequence; arrays are on the member/typedef.
struct TypeNode {
  enum class Kind { kPrimitive, kStruct, kEnum, kSequence, kArray } kind = Kind::kPrimitive;
  std::string name;  // full name of a struct or enum
  Prim prim = Prim::kNone;
  std::vector<Member> members;                  // struct
  std::map<std::uint32_t, std::string> enumerators;  // enum
  const TypeNode* element = nullptr;            // sequence, array
  std::vector<std::int64_t> dims;               // array
  std::int64_t bound = 0;                       // a string's or sequence's bound; 0: unbounded
  int depth = 0;                                // struct: nesting of structs in it (1: none)
};

struct Member {
  std::string name;
  const TypeNode* type = nullptr;
};

// What a Schema holds (Schema::Impl is this; the parser fills it).
struct SchemaData {
  std::vector<std::unique_ptr<TypeNode>> nodes;
  std::map<std::string, const TypeNode*> types;  // structs, enums, typedefs by full name
  std::map<std::string, std::int64_t> consts;    // by full name
  std::map<Prim, const TypeNode*> prims;         // unbounded strings and the other primitives
};
struct Schema::Impl : SchemaData {};

struct Token {
  std::string text;
  int line = 0;
  bool number = false;
};
// The tokens of `idl` (tokenize.cpp). Throws SchemaError for an unterminated comment, or when
// there are more than `max_tokens`.
std::vector<Token> tokenize(const std::string& idl, std::size_t max_tokens);

// "::a::B" -> "a::B".
inline std::string withoutRoot(const std::string& name) { return name.rfind("::", 0) == 0 ? name.substr(2) : name; }

// The struct `type` of the schema (SchemaError if there is none).
const TypeNode& structNode(const SchemaData& s, const std::string& type);

// Size and alignment of a primitive's CDR representation (a string: its 4-byte length).
inline std::size_t primitiveSize(Prim p) {
  switch (p) {
    case Prim::kBool: case Prim::kOctet: case Prim::kChar: case Prim::kInt8: case Prim::kUint8: return 1;
    case Prim::kInt16: case Prim::kUint16: return 2;
    case Prim::kInt32: case Prim::kUint32: case Prim::kFloat: case Prim::kString: return 4;
    case Prim::kInt64: case Prim::kUint64: case Prim::kDouble: return 8;
    case Prim::kNone: break;
  }
  return 1;
}

}  // namespace singularis::cdr
