// Decoding and encoding CDR samples from their omgidl schema text, with no DDS: what `singularis
// topic echo` prints and `topic pub` writes, and the size bound of a type a tool learned from the
// wire (record::TypeCatalog). Pure code, no middleware include.
//
// The schema is the self-contained IDL text a recorder stores (TopicType::idl): modules, consts
// (integer expressions of literals and other consts), structs (final: plain XCDR1 members in
// order), enums (32-bit), typedefs, fixed arrays, bounded or unbounded strings and sequences,
// nested structs, the primitive types; comments and preprocessor lines are skipped. Annotations
// are accepted (@final, @key, @topic, ... have no effect on XCDR1); a struct annotated @appendable
// or @mutable (or @extensibility(APPENDABLE|MUTABLE)) is refused with a SchemaError, as are
// @optional and @external members: Fast DDS 2.9 writes XCDR1, the encoding of final types. The sample is the bytes DDS delivers: the 4-byte encapsulation header (CDR_BE 00 00 or
// CDR_LE 00 01) and the XCDR1 payload, aligned relative to the payload's start (8-byte types to 8).
//
// The text may come from the network (a type description another program advertised): parsing is
// bounded by Limits (text size, tokens, nesting, array elements; integer expressions checked for
// overflow), so that a hostile text costs at most a bounded amount of time and memory and ends in a
// SchemaError, never in a crash; nothing in it is run.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace singularis::cdr {

// A schema that does not parse ("line 12: expected ';' after member 'q'"), or a sample that does
// not fit its type ("JointState.q[3]: sample ends at byte 96").
class SchemaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// A value that does not fit its type ("JointTorqueCommand.tau: 13 elements, the array has 12").
class EncodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a schema text may hold at most (SchemaError beyond).
struct Limits {
  std::size_t max_text = 1u << 20;            // bytes of IDL text
  std::size_t max_tokens = 1u << 18;          // tokens
  int max_depth = 32;                         // nesting of modules, sequences, structs in structs
  std::int64_t max_array_elements = 1 << 24;  // elements of one array member (all dimensions)
};

struct TypeNode;

class Schema {
 public:
  // Parses `idl`. Throws SchemaError.
  explicit Schema(const std::string& idl, const Limits& limits = Limits());
  ~Schema();
  Schema(Schema&&) noexcept;
  Schema& operator=(Schema&&) noexcept;

  // Whether a struct of that full name ("singularis::msg::JointState", or "::..." ) is defined.
  bool hasStruct(const std::string& name) const;
  // The value of an integer const by full name (throws SchemaError if absent).
  std::int64_t constant(const std::string& name) const;
  // Decodes one sample of struct `type` (full name) into a JSON object: members in declaration
  // order, arrays as (nested) arrays, strings as strings, booleans as booleans, enums as their
  // enumerator's name, 64-bit integers as numbers. Throws DecodeError (and SchemaError for an
  // unknown type).
  nlohmann::ordered_json decode(const std::string& type, const std::uint8_t* data, std::size_t size) const;

  // The largest serialized sample of struct `type`, bytes, the 4-byte encapsulation included (a
  // generated type support's m_typeSize: every bounded string and sequence at its bound, the
  // payload rounded up to 4 bytes); nullopt
  // when the type has an unbounded string or sequence. Throws SchemaError for an unknown type.
  std::optional<std::uint64_t> maxSerializedSize(const std::string& type) const;

  // Encodes `value` as a sample of struct `type`: the encapsulation header CDR_LE (00 01 00 00)
  // and the XCDR1 payload, as a Fast DDS writer sends it. `value` is a JSON object of the members
  // (as decode() gives them); a member left out is zero (numbers, booleans, the first enumerator),
  // empty (strings, sequences) or, for a struct, made of such; an array given shorter is padded
  // with zeros. Refused with an EncodeError naming the member's path: a member the struct does not
  // have, a number out of the member type's range or not finite, a fraction for an integer, a
  // string or sequence longer than its bound, an array longer than its dimension, an enumerator
  // the enum does not have, a value of the wrong kind. Throws SchemaError for an unknown type.
  std::vector<std::uint8_t> encode(const std::string& type, const nlohmann::json& value) const;

  // The member names of struct `type`, in order (for messages and completion).
  std::vector<std::string> memberNames(const std::string& type) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace singularis::cdr
