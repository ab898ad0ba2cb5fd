#include "trust_filter.hpp"

#include "../access.hpp"

#include <fastdds/rtps/common/CacheChange.h>
#include <fastrtps/config.h>

#include <unistd.h>

#include <cstddef>
#include <cstring>

static_assert(FASTRTPS_VERSION_MAJOR == 2 && FASTRTPS_VERSION_MINOR == 9,
              "TrustFilter reads the CacheChange_t around the payload Fast DDS 2.9 passes to a content filter "
              "(trust_filter.hpp): check ContentFilteredTopicImpl::is_relevant of this version");

namespace singularis::framework::rt {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

bool TrustFilter::accepts(const std::uint8_t* prefix) const {
  if (trusted_.fixed()) return trusted_.trustsGuid(prefix);
  std::string name;
  if (!discovery_.nameOf(prefix, name)) return true;  // not discovered yet: the take decides
  for (const std::string& n : own_names_)
    if (n == name) return true;
  return false;
}

bool TrustFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo& info, const GUID_t&) const {
  // The change that holds `payload` (trust_filter.hpp): its writer.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Winvalid-offsetof"  // (CacheChange_t has a virtual destructor; GCC lays it out as any)
  const auto* change = reinterpret_cast<const rtps::CacheChange_t*>(reinterpret_cast<const char*>(&payload) -
                                                                     offsetof(rtps::CacheChange_t, serializedPayload));
#pragma GCC diagnostic pop
  const rtps::GUID_t& writer =
      info.sample_identity.writer_guid() != rtps::GUID_t::unknown() ? info.sample_identity.writer_guid() : change->writerGUID;
  const std::uint8_t* prefix = writer.guidPrefix.value;
  if (accepts(prefix)) return true;
  bool expected = false;
  if (claimed_.compare_exchange_strong(expected, true, std::memory_order_acq_rel)) {
    std::memcpy(first_.data(), prefix, 12);
    std::memcpy(first_.data() + 12, writer.entityId.value, 4);
    first_ready_.store(true, std::memory_order_release);
  }
  if (port_ != nullptr) detail::PortAccess::refuseFiltered(*port_);
  return false;
}

bool TrustFilter::firstRefused(std::array<std::uint8_t, 16>& guid) const {
  if (!first_ready_.load(std::memory_order_acquire)) return false;
  guid = first_;
  return true;
}

std::string TrustFilterFactory::add(InputBase* port) {
  std::lock_guard<std::mutex> lock(m_);
  // Names this process's filters: another process's are not this factory's (writer-side filtering).
  const std::string key = "process " + std::to_string(::getpid()) + " filter " + std::to_string(next_++);
  filters_.emplace(key, std::make_unique<TrustFilter>(trusted_, discovery_, own_names_, port));
  return key;
}

const TrustFilter* TrustFilterFactory::find(const std::string& parameter) const {
  std::lock_guard<std::mutex> lock(m_);
  const auto it = filters_.find(parameter);
  return it == filters_.end() ? nullptr : it->second.get();
}

fdds::IContentFilterFactory::ReturnCode_t TrustFilterFactory::create_content_filter(
    const char* filter_class_name, const char*, const fdds::TopicDataType*, const char* filter_expression,
    const ParameterSeq& filter_parameters, fdds::IContentFilter*& filter_instance) {
  if (std::strcmp(filter_class_name, kClassName) != 0 || filter_expression == nullptr ||
      std::strcmp(filter_expression, kExpression) != 0 || filter_parameters.length() != 1)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  const TrustFilter* f = find(filter_parameters[0]);
  // Another process's reader (a writer here asks on its behalf): no writer-side filtering.
  if (f == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  filter_instance = const_cast<TrustFilter*>(f);
  return ReturnCode_t::RETCODE_OK;
}

fdds::IContentFilterFactory::ReturnCode_t TrustFilterFactory::delete_content_filter(const char*,
                                                                                   fdds::IContentFilter*) {
  return ReturnCode_t::RETCODE_OK;  // the factory owns its filters (freed with it)
}

}  // namespace singularis::framework::rt
