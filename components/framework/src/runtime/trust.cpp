#include "trust.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace singularis::framework::rt {

void TrustedWriters::fix(const std::vector<GuidPrefix>& prefixes) {
  if (fixed()) return;  // once: the content filters read the set without a lock
  prefixes_.clear();
  const GuidPrefix zero{};
  for (const GuidPrefix& p : prefixes)
    if (p != zero && std::find(prefixes_.begin(), prefixes_.end(), p) == prefixes_.end()) prefixes_.push_back(p);
  fixed_.store(true, std::memory_order_release);
}

bool TrustedWriters::trusts(const eprosima::fastdds::dds::InstanceHandle_t& writer) const noexcept {
  return trustsGuid(writer.value);
}

bool TrustedWriters::trustsGuid(const std::uint8_t* guid) const noexcept {
  for (const GuidPrefix& p : prefixes_)
    if (std::memcmp(p.data(), guid, p.size()) == 0) return true;
  return false;
}

std::string guidText(const std::uint8_t* bytes, std::size_t n) {
  std::string s;
  char b[4];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", bytes[i]);
    s += (i ? "." : "") + std::string(b);
  }
  return s;
}

}  // namespace singularis::framework::rt
