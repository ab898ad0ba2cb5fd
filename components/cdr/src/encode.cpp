// Encoding a JSON value as an XCDR1 sample of a parsed schema's struct (little endian).
#include "nodes.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace singularis::cdr {

namespace {

const char* kindOf(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::number_float: return "a number";
    case nlohmann::json::value_t::number_integer: case nlohmann::json::value_t::number_unsigned: return "an integer";
    default: return "a value";
  }
}

class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}

  // `j` null: the type's zero value.
  void value(const TypeNode& t, const nlohmann::json& j, std::string& path) {
    switch (t.kind) {
      case TypeNode::Kind::kPrimitive: primitive(t, j, path); return;
      case TypeNode::Kind::kEnum: enumerator(t, j, path); return;
      case TypeNode::Kind::kStruct: structure(t, j, path); return;
      case TypeNode::Kind::kSequence: {
        if (!j.is_null() && !j.is_array()) fail(path, std::string("expected an array, got ") + kindOf(j));
        const std::size_t n = j.is_null() ? 0 : j.size();
        if (t.bound > 0 && n > static_cast<std::uint64_t>(t.bound))
          fail(path, std::to_string(n) + " elements, the sequence holds at most " + std::to_string(t.bound));
        raw(4, n);
        for (std::size_t i = 0; i < n; ++i) element(*t.element, j[i], path, i);
        return;
      }
      case TypeNode::Kind::kArray: array(t, j, 0, path); return;
    }
  }

 private:
  [[noreturn]] static void fail(const std::string& path, const std::string& what) { throw EncodeError(path + ": " + what); }

  void element(const TypeNode& t, const nlohmann::json& j, std::string& path, std::size_t i) {
    const std::size_t keep = path.size();
    path += "[" + std::to_string(i) + "]";
    value(t, j, path);
    path.resize(keep);
  }

  void array(const TypeNode& t, const nlohmann::json& j, std::size_t dim, std::string& path) {
    if (!j.is_null() && !j.is_array()) fail(path, std::string("expected an array, got ") + kindOf(j));
    const std::int64_t n = t.dims[dim];
    if (!j.is_null() && j.size() > static_cast<std::uint64_t>(n))
      fail(path, std::to_string(j.size()) + " elements, the array has " + std::to_string(n));
    static const nlohmann::json none;
    for (std::int64_t i = 0; i < n; ++i) {
      const nlohmann::json& e = !j.is_null() && static_cast<std::size_t>(i) < j.size() ? j[static_cast<std::size_t>(i)] : none;
      const std::size_t keep = path.size();
      path += "[" + std::to_string(i) + "]";
      if (dim + 1 < t.dims.size())
        array(t, e, dim + 1, path);
      else
        value(*t.element, e, path);
      path.resize(keep);
    }
  }

  void structure(const TypeNode& t, const nlohmann::json& j, std::string& path) {
    if (!j.is_null() && !j.is_object()) fail(path, std::string("expected an object, got ") + kindOf(j));
    if (j.is_object())
      for (auto it = j.begin(); it != j.end(); ++it) {
        bool found = false;
        for (const Member& m : t.members) found = found || m.name == it.key();
        if (!found) {
          std::string names;
          for (const Member& m : t.members) names += (names.empty() ? "" : ", ") + m.name;
          fail(path, "no member '" + it.key() + "' in " + t.name + " (its members: " + names + ")");
        }
      }
    static const nlohmann::json none;
    for (const Member& m : t.members) {
      const std::size_t keep = path.size();
      path += "." + m.name;
      value(*m.type, j.is_object() && j.contains(m.name) ? j.at(m.name) : none, path);
      path.resize(keep);
    }
  }

  void enumerator(const TypeNode& t, const nlohmann::json& j, const std::string& path) {
    if (j.is_null()) {
      raw(4, t.enumerators.empty() ? 0 : t.enumerators.begin()->first);
      return;
    }
    if (j.is_string()) {
      for (const auto& [v, name] : t.enumerators)
        if (name == j.get<std::string>()) {
          raw(4, v);
          return;
        }
    } else if (j.is_number_integer() || j.is_number_unsigned()) {
      const std::int64_t v = j.get<std::int64_t>();
      if (v >= 0 && v <= 0xFFFFFFFFLL && t.enumerators.count(static_cast<std::uint32_t>(v)) > 0) {
        raw(4, static_cast<std::uint64_t>(v));
        return;
      }
    }
    std::string names;
    for (const auto& [v, name] : t.enumerators) names += (names.empty() ? "" : ", ") + name;
    fail(path, "expected an enumerator of " + t.name + " (" + names + "), got " + j.dump());
  }

  // An integer value of `j` within [lo, hi] (a float without fraction is accepted).
  static std::int64_t signedValue(const nlohmann::json& j, std::int64_t lo, std::int64_t hi, const std::string& path) {
    if (j.is_null()) return 0;
    if (j.is_number_unsigned()) {
      const std::uint64_t u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) fail(path, j.dump() + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return static_cast<std::int64_t>(u);
    }
    if (j.is_number_integer()) {
      const std::int64_t v = j.get<std::int64_t>();
      if (v < lo || v > hi) fail(path, j.dump() + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return v;
    }
    if (j.is_number_float()) {
      const double d = j.get<double>();
      if (!std::isfinite(d) || d != std::floor(d)) fail(path, "expected an integer, got " + j.dump());
      if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
        fail(path, j.dump() + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return static_cast<std::int64_t>(d);
    }
    fail(path, std::string("expected an integer, got ") + kindOf(j));
  }
  static std::uint64_t unsignedValue(const nlohmann::json& j, std::uint64_t hi, const std::string& path) {
    if (j.is_null()) return 0;
    if (j.is_number_unsigned()) {
      const std::uint64_t u = j.get<std::uint64_t>();
      if (u > hi) fail(path, j.dump() + " is out of range [0, " + std::to_string(hi) + "]");
      return u;
    }
    if (j.is_number_integer()) {
      const std::int64_t v = j.get<std::int64_t>();
      if (v < 0 || static_cast<std::uint64_t>(v) > hi) fail(path, j.dump() + " is out of range [0, " + std::to_string(hi) + "]");
      return static_cast<std::uint64_t>(v);
    }
    if (j.is_number_float()) {
      const double d = j.get<double>();
      if (!std::isfinite(d) || d != std::floor(d)) fail(path, "expected an integer, got " + j.dump());
      if (d < 0 || d > static_cast<double>(hi)) fail(path, j.dump() + " is out of range [0, " + std::to_string(hi) + "]");
      return static_cast<std::uint64_t>(d);
    }
    fail(path, std::string("expected an integer, got ") + kindOf(j));
  }
  static double realValue(const nlohmann::json& j, const std::string& path) {
    if (j.is_null()) return 0.0;
    if (!j.is_number()) fail(path, std::string("expected a number, got ") + kindOf(j));
    const double d = j.get<double>();
    if (!std::isfinite(d)) fail(path, "expected a finite number, got " + j.dump());
    return d;
  }

  void primitive(const TypeNode& t, const nlohmann::json& j, const std::string& path) {
    switch (t.prim) {
      case Prim::kBool:
        if (!j.is_null() && !j.is_boolean()) fail(path, std::string("expected true or false, got ") + kindOf(j));
        raw(1, j.is_null() ? 0 : j.get<bool>() ? 1 : 0);
        return;
      case Prim::kChar:
        if (j.is_string()) {
          const std::string c = j.get<std::string>();
          if (c.size() != 1) fail(path, "expected one character, got " + j.dump());
          raw(1, static_cast<unsigned char>(c[0]));
          return;
        }
        raw(1, unsignedValue(j, 255, path));
        return;
      case Prim::kOctet: case Prim::kUint8: raw(1, unsignedValue(j, 255, path)); return;
      case Prim::kInt8: raw(1, static_cast<std::uint64_t>(signedValue(j, -128, 127, path))); return;
      case Prim::kInt16: raw(2, static_cast<std::uint64_t>(signedValue(j, -32768, 32767, path))); return;
      case Prim::kUint16: raw(2, unsignedValue(j, 65535, path)); return;
      case Prim::kInt32: raw(4, static_cast<std::uint64_t>(signedValue(j, INT32_MIN, INT32_MAX, path))); return;
      case Prim::kUint32: raw(4, unsignedValue(j, UINT32_MAX, path)); return;
      case Prim::kInt64: raw(8, static_cast<std::uint64_t>(signedValue(j, INT64_MIN, INT64_MAX, path))); return;
      case Prim::kUint64: raw(8, unsignedValue(j, UINT64_MAX, path)); return;
      case Prim::kFloat: {
        const double d = realValue(j, path);
        if (std::fabs(d) > std::numeric_limits<float>::max()) fail(path, j.dump() + " does not fit in a float");
        const float f = static_cast<float>(d);
        std::uint32_t bits;
        std::memcpy(&bits, &f, 4);
        raw(4, bits);
        return;
      }
      case Prim::kDouble: {
        const double d = realValue(j, path);
        std::uint64_t bits;
        std::memcpy(&bits, &d, 8);
        raw(8, bits);
        return;
      }
      case Prim::kString: {
        if (!j.is_null() && !j.is_string()) fail(path, std::string("expected a string, got ") + kindOf(j));
        const std::string s = j.is_null() ? std::string() : j.get<std::string>();
        if (s.find('\0') != std::string::npos) fail(path, "a string with a NUL character");
        if (t.bound > 0 && s.size() > static_cast<std::uint64_t>(t.bound))
          fail(path, std::to_string(s.size()) + " bytes, the string holds at most " + std::to_string(t.bound));
        raw(4, s.size() + 1);
        out_.insert(out_.end(), s.begin(), s.end());
        out_.push_back(0);
        return;
      }
      case Prim::kNone: break;
    }
    fail(path, "no type");
  }

  // `n` bytes of `v`, little endian, aligned to `n` from the payload's start (after the header).
  void raw(std::size_t n, std::uint64_t v) {
    while ((out_.size() - 4) % n != 0) out_.push_back(0);
    for (std::size_t i = 0; i < n; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }

  std::vector<std::uint8_t>& out_;
};

}  // namespace

std::vector<std::uint8_t> Schema::encode(const std::string& type, const nlohmann::json& value) const {
  const TypeNode& t = structNode(*impl_, type);
  std::vector<std::uint8_t> out = {0x00, 0x01, 0x00, 0x00};  // CDR_LE, no options
  Writer w(out);
  std::string path = type.substr(type.rfind(':') == std::string::npos ? 0 : type.rfind(':') + 1);
  w.value(t, value, path);
  return out;
}

}  // namespace singularis::cdr
