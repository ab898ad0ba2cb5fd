// Decoding an XCDR1 sample with a parsed schema into JSON.
#include "nodes.hpp"

#include <cstring>

namespace singularis::cdr {

namespace {

class Walker {
 public:
  Walker(const std::uint8_t* data, std::size_t size, bool little) : data_(data), size_(size), little_(little) {}

  nlohmann::ordered_json value(const TypeNode& t, std::string& path) {
    switch (t.kind) {
      case TypeNode::Kind::kPrimitive: return primitive(t.prim, path);
      case TypeNode::Kind::kEnum: {
        const std::uint32_t v = static_cast<std::uint32_t>(integer(4, false, path));
        auto it = t.enumerators.find(v);
        if (it == t.enumerators.end()) throw DecodeError(path + ": enumerator " + std::to_string(v) + " not in " + t.name);
        return it->second;
      }
      case TypeNode::Kind::kStruct: {
        nlohmann::ordered_json o = nlohmann::ordered_json::object();
        for (const Member& m : t.members) {
          const std::size_t keep = path.size();
          path += "." + m.name;
          o[m.name] = value(*m.type, path);
          path.resize(keep);
        }
        return o;
      }
      case TypeNode::Kind::kSequence: {
        const std::uint64_t n = static_cast<std::uint64_t>(integer(4, false, path));
        if (n > size_) throw DecodeError(path + ": sequence length " + std::to_string(n) + " exceeds the sample");
        nlohmann::ordered_json a = nlohmann::ordered_json::array();
        for (std::uint64_t i = 0; i < n; ++i) {
          const std::size_t keep = path.size();
          path += "[" + std::to_string(i) + "]";
          a.push_back(value(*t.element, path));
          path.resize(keep);
        }
        return a;
      }
      case TypeNode::Kind::kArray: return array(t, 0, path);
    }
    return nullptr;
  }

  std::size_t offset() const { return pos_; }

 private:
  nlohmann::ordered_json array(const TypeNode& t, std::size_t dim, std::string& path) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (std::int64_t i = 0; i < t.dims[dim]; ++i) {
      const std::size_t keep = path.size();
      path += "[" + std::to_string(i) + "]";
      a.push_back(dim + 1 < t.dims.size() ? array(t, dim + 1, path) : value(*t.element, path));
      path.resize(keep);
    }
    return a;
  }

  void align(std::size_t n, const std::string& path) {
    const std::size_t p = (pos_ + n - 1) / n * n;
    if (p > size_) throw DecodeError(path + ": the sample ends at byte " + std::to_string(size_));
    pos_ = p;
  }
  const std::uint8_t* take(std::size_t n, const std::string& path) {
    if (pos_ + n > size_)
      throw DecodeError(path + ": the sample ends at byte " + std::to_string(size_) + " (needs " +
                        std::to_string(pos_ + n) + ")");
    const std::uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  std::uint64_t raw(std::size_t n, const std::string& path) {
    align(n, path);
    const std::uint8_t* p = take(n, path);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[little_ ? i : n - 1 - i]) << (8 * i);
    return v;
  }
  std::int64_t integer(std::size_t n, bool is_signed, const std::string& path) {
    const std::uint64_t v = raw(n, path);
    if (!is_signed || n == 8) return static_cast<std::int64_t>(v);
    const std::uint64_t sign = 1ULL << (8 * n - 1);
    return static_cast<std::int64_t>((v ^ sign) - sign);
  }
  nlohmann::ordered_json primitive(Prim p, const std::string& path) {
    switch (p) {
      case Prim::kBool: return raw(1, path) != 0;
      case Prim::kOctet: case Prim::kUint8: case Prim::kChar: return raw(1, path);
      case Prim::kInt8: return integer(1, true, path);
      case Prim::kInt16: return integer(2, true, path);
      case Prim::kUint16: return raw(2, path);
      case Prim::kInt32: return integer(4, true, path);
      case Prim::kUint32: return raw(4, path);
      case Prim::kInt64: return integer(8, true, path);
      case Prim::kUint64: return raw(8, path);
      case Prim::kFloat: {
        const std::uint32_t bits = static_cast<std::uint32_t>(raw(4, path));
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
      }
      case Prim::kDouble: {
        const std::uint64_t bits = raw(8, path);
        double d;
        std::memcpy(&d, &bits, 8);
        return d;
      }
      case Prim::kString: {
        const std::uint64_t n = raw(4, path);  // bytes including the terminating NUL
        if (n == 0) return std::string();
        const std::uint8_t* s = take(static_cast<std::size_t>(n), path);
        return std::string(reinterpret_cast<const char*>(s), static_cast<std::size_t>(n) - 1);
      }
      case Prim::kNone: break;
    }
    throw DecodeError(path + ": no type");
  }

  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  bool little_;
};

}  // namespace

nlohmann::ordered_json Schema::decode(const std::string& type, const std::uint8_t* data, std::size_t size) const {
  const TypeNode& t = structNode(*impl_, type);
  if (size < 4) throw DecodeError("sample of " + std::to_string(size) + " bytes: no encapsulation header");
  if (data[0] != 0 || data[1] > 1)
    throw DecodeError("encapsulation " + std::to_string(data[0]) + "." + std::to_string(data[1]) +
                      ": only plain CDR (XCDR1, big or little endian) is decoded");
  Walker w(data + 4, size - 4, data[1] == 1);
  std::string path = type.substr(type.rfind(':') == std::string::npos ? 0 : type.rfind(':') + 1);
  return w.value(t, path);
}

}  // namespace singularis::cdr
