// Who may ask the process's switch and load services (components/framework/README.md, "Who may
// operate"): the deployment's own participants (trust.hpp: fixed at the start barrier) and the
// operators the deployment declares (<operator participant="NAME"> or guid_prefix="…"), by the
// DDS identity of the request's writer (SampleInfo::publication_handle: its participant's GUID
// prefix, and the name that participant announced in discovery). A load request needs an
// operator with load="true": loading is off unless the deployment allows it. Everything else is
// refused, counted per sender and request, and named (the report, the status topic, one warning
// per sender).
//
// Without DDS Security this is not authentication: a participant announces its own name and
// GUID prefix, and a hostile RTPS sender can announce anyone's (docs/security.md). With security,
// the permissions decide first who may write a request at all (only the operator identity); this
// rule applies on top.
//
// Threads: admit() runs on the service thread only; refused(), count() and latest() on any thread
// (the wait/report thread, the status thread) under the guard's mutex, never on a control cycle.
#pragma once

#include "context.hpp"
#include "discovery.hpp"
#include "trust.hpp"

#include <fastdds/dds/common/InstanceHandle.hpp>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace singularis::framework::rt {

class RequestGuard {
 public:
  RequestGuard(const ProcessContext& ctx, const TrustedWriters& trusted, const Discovery& discovery)
      : ctx_(ctx), trusted_(trusted), discovery_(discovery) {}

  // Whether the request written by `writer` may be served (`load`: a load request). If not,
  // counts it under its sender and `what`, logs the first refusal of each sender, and gives the
  // reason for the reply in `why`. Not real-time.
  bool admit(const eprosima::fastdds::dds::InstanceHandle_t& writer, bool load, const std::string& what,
             std::string& why);

  std::vector<RefusedRequest> refused() const;
  std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  // "who: what (why)" of the latest refusal ("" if none): what the status topic carries.
  std::string latest() const;

  // Distinct (sender, request) pairs kept; further ones are counted in the last entry.
  static constexpr std::size_t kMaxRefusedKinds = 32;

 private:
  const OperatorSpec* operatorFor(const std::uint8_t* prefix, const std::string& name, bool named) const;

  const ProcessContext& ctx_;
  const TrustedWriters& trusted_;
  const Discovery& discovery_;
  mutable std::mutex m_;
  std::vector<RefusedRequest> refused_;
  std::vector<GuidPrefix> warned_;  // senders already named in a warning
  std::string latest_;
  std::atomic<std::uint64_t> count_{0};
};

// A string from the network made fit for a message: at most `max` characters, anything that is
// not printable ASCII replaced by '?'.
std::string printable(const std::string& s, std::size_t max = 200);

}  // namespace singularis::framework::rt
