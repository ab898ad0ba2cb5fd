// The largest XCDR1 sample of a type: every bounded string and sequence at its bound, laid out
// from the payload's start with each member aligned to its size (8-byte types to 8), rounded up to
// 4 and with the encapsulation header, as a fastddsgen type support computes its m_typeSize.
#include "nodes.hpp"

#include <array>

namespace singularis::cdr {

namespace {

constexpr std::uint64_t kUnbounded = ~std::uint64_t{0};

class Sizer {
 public:
  // The offset after the largest value of `t` that starts at `pos`; kUnbounded if it has none
  // (or it does not fit in 64 bits).
  std::uint64_t after(const TypeNode& t, std::uint64_t pos) {
    if (pos == kUnbounded) return kUnbounded;
    switch (t.kind) {
      case TypeNode::Kind::kPrimitive:
        if (t.prim == Prim::kString) {
          if (t.bound == 0) return kUnbounded;
          return add(align(pos, 4), 4 + static_cast<std::uint64_t>(t.bound) + 1);
        }
        return add(align(pos, primitiveSize(t.prim)), primitiveSize(t.prim));
      case TypeNode::Kind::kEnum: return add(align(pos, 4), 4);
      case TypeNode::Kind::kStruct:
        for (const Member& m : t.members) pos = after(*m.type, pos);
        return pos;
      case TypeNode::Kind::kSequence:
        if (t.bound == 0) return kUnbounded;
        return repeat(*t.element, add(align(pos, 4), 4), static_cast<std::uint64_t>(t.bound));
      case TypeNode::Kind::kArray: {
        std::uint64_t n = 1;
        for (std::int64_t d : t.dims) n *= static_cast<std::uint64_t>(d);  // bounded by Limits
        return repeat(*t.element, pos, n);
      }
    }
    return kUnbounded;
  }

 private:
  static std::uint64_t align(std::uint64_t pos, std::uint64_t n) { return pos == kUnbounded ? pos : (pos + n - 1) / n * n; }
  static std::uint64_t add(std::uint64_t a, std::uint64_t b) {
    return a == kUnbounded || b == kUnbounded || a > kUnbounded - b ? kUnbounded : a + b;
  }
  // `n` values of `t` one after the other. A value's size depends only on where it starts modulo
  // 8 (no alignment is larger), so each is computed once per residue, and the residues repeat
  // after at most 8 values: whole periods are added at once (a bound may be huge).
  std::uint64_t repeat(const TypeNode& t, std::uint64_t pos, std::uint64_t n) {
    std::array<std::uint64_t, 8> grow{};
    std::array<bool, 8> known{};
    std::array<std::uint64_t, 8> seen_at{}, pos_at{};  // index and offset of a residue's first visit
    std::array<bool, 8> seen{};
    for (std::uint64_t i = 0; i < n && pos != kUnbounded; ++i) {
      const std::size_t r = pos % 8;
      if (seen[r]) {  // a period: values seen_at[r] .. i-1 grew the offset by pos - pos_at[r]
        const std::uint64_t period = i - seen_at[r], bytes = pos - pos_at[r];
        const std::uint64_t periods = (n - i) / period;
        if (periods > 0 && bytes > 0 && periods > (kUnbounded - pos) / bytes) return kUnbounded;
        pos += periods * bytes;
        i += periods * period;
        seen.fill(false);
        if (i >= n) break;
      }
      seen[r] = true;
      seen_at[r] = i;
      pos_at[r] = pos;
      if (!known[r]) {
        const std::uint64_t end = after(t, r);
        grow[r] = end == kUnbounded ? kUnbounded : end - r;
        known[r] = true;
      }
      pos = add(pos, grow[r]);
    }
    return pos;
  }
};

}  // namespace

std::optional<std::uint64_t> Schema::maxSerializedSize(const std::string& type) const {
  const std::uint64_t end = Sizer().after(structNode(*impl_, type), 0);
  if (end == kUnbounded || end > kUnbounded - 8) return std::nullopt;
  // As a generated type support's m_typeSize: rounded up to 4 ("possible submessage alignment"),
  // plus the encapsulation header.
  return (end + 3) / 4 * 4 + 4;
}

}  // namespace singularis::cdr
