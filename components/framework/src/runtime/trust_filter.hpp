// Keeping the samples of writers outside the deployment out of a reader's history (trust.hpp says
// who is trusted). A reader's history is shared by every writer it matched (Fast DDS 2.9 cannot
// ignore a participant), so a foreign writer that sends faster than the reader is taken pushes the
// deployment's own samples out of a KEEP_LAST history before the runtime can refuse its samples
// (the realtime command reader keeps 1: any foreign sample after the cycle's command displaced it).
// So every input of a topic the deployment writes reads a ContentFilteredTopic with this custom
// filter class: Fast DDS evaluates it on reception, before the sample takes a slot of the history
// (StatelessReader/StatefulReader::processDataMsg, for UDP, shared memory, data-sharing and
// intra-process alike), and a refused sample is counted and dropped there. The runtime's check at
// take time (executor.cpp, drain) stays, for what was accepted before the trusted set was fixed.
//
// Before the trusted set is fixed (the start barrier), a sample is accepted if its participant
// announced the name of one of the deployment's processes ("singularis/<deployment>/<process>") or
// has not been discovered yet; afterwards only trusted participants' samples are.
//
// How the filter learns the writer: Fast DDS 2.9.1 passes the filter the serializedPayload member
// of the CacheChange_t it is deciding on (ContentFilteredTopicImpl::is_relevant), and the sample's
// FilterSampleInfo carries the writer's GUID only when the writer sent a related-sample identity;
// so the filter reads CacheChange_t::writerGUID of the change that holds the payload. That is a
// fact of the 2.9 sources, checked at compile time against the version (Debian's 2.9.1 is the
// project's fixed choice) and by RuntimeForeignWriters.* (a refused flood is counted by the filter).
//
// Writer-side filtering: other processes of the deployment register the same class, so their
// writers would evaluate the filter on behalf of this reader; the factory refuses to make a filter
// for a reader that is not its own (the expression parameter names the process's filters), so
// writers send everything and the reader decides (nothing is added to the writer's cycle).
//
// Threads: add() on the thread that creates the readers (start, the loader); evaluate() on Fast
// DDS's receiving threads (several at once), lock-free except for the discovery lookup before the
// trusted set is fixed; the counters are atomic.
#pragma once

#include "discovery.hpp"
#include "trust.hpp"

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace singularis::framework {
class InputBase;
}

namespace singularis::framework::rt {

class TrustFilter final : public eprosima::fastdds::dds::IContentFilter {
 public:
  TrustFilter(const TrustedWriters& trusted, const Discovery& discovery, const std::vector<std::string>& own_names,
              InputBase* port)
      : trusted_(trusted), discovery_(discovery), own_names_(own_names), port_(port) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& info,
                const GUID_t& reader_guid) const override;

  // The GUID of the first writer refused (false if none yet). Any thread.
  bool firstRefused(std::array<std::uint8_t, 16>& guid) const;

 private:
  bool accepts(const std::uint8_t* prefix) const;

  const TrustedWriters& trusted_;
  const Discovery& discovery_;
  const std::vector<std::string>& own_names_;
  InputBase* port_;
  mutable std::atomic<bool> claimed_{false}, first_ready_{false};
  mutable std::array<std::uint8_t, 16> first_{};
};

class TrustFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  static constexpr const char* kClassName = "singularis_trusted_writers";
  static constexpr const char* kExpression = "writers of the deployment";

  TrustFilterFactory(const TrustedWriters& trusted, const Discovery& discovery)
      : trusted_(trusted), discovery_(discovery) {}

  // The participant names of the deployment's processes (before the first add()).
  void setOwnNames(std::vector<std::string> names) { own_names_ = std::move(names); }
  // A filter whose refusals count against `port`; the expression parameter that names it.
  std::string add(InputBase* port);
  const TrustFilter* find(const std::string& parameter) const;

  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;

 private:
  const TrustedWriters& trusted_;
  const Discovery& discovery_;
  std::vector<std::string> own_names_;
  mutable std::mutex m_;  // add() and the lookups (the creating thread, Fast DDS's discovery threads)
  std::map<std::string, std::unique_ptr<TrustFilter>> filters_;
  std::uint64_t next_ = 0;
};

}  // namespace singularis::framework::rt
