// Who may write to the process's inputs: the deployment's own DDS participants.
//
// Every process announces the GUID prefix of its data participant in its ProcessState messages
// (barrier.hpp); when the start barrier completes, the process fixes the set of trusted prefixes:
// its own and the one each other process announced (a single-process deployment: its own only).
// A DDS input whose topic the deployment writes (at least one declared writer) accepts a sample
// only from a writer of a trusted participant (SampleInfo::publication_handle is the writer's
// GUID: the 12-byte participant prefix, then the 4-byte entity id); the others are refused and
// counted (InputBase::foreignSamples). An input of a topic no component writes (external="true":
// a replayer, a tool) accepts any writer.
//
// Without DDS Security this is a filter against a second deployment or a stray program, not
// authentication: a hostile RTPS sender can put any GUID prefix in its messages.
//
// Threads: fix() runs once on the thread calling Runtime::start(), before any component thread
// exists; trusts() is then called by the component threads, read-only, without a lock (and by
// Fast DDS's receiving threads through the readers' content filter, once fixed() says so).
#pragma once

#include <fastdds/dds/common/InstanceHandle.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace singularis::framework::rt {

using GuidPrefix = std::array<std::uint8_t, 12>;

class TrustedWriters {
 public:
  // Fixes the set (duplicates and all-zero prefixes are dropped). Not real-time.
  void fix(const std::vector<GuidPrefix>& prefixes);
  // (Acquire: a thread that sees it fixed sees the set; Fast DDS's threads ask, trust_filter.hpp.)
  bool fixed() const noexcept { return fixed_.load(std::memory_order_acquire); }
  // Whether the writer with this handle belongs to a trusted participant. Real-time safe.
  bool trusts(const eprosima::fastdds::dds::InstanceHandle_t& writer) const noexcept;
  // Whether the endpoint with this 16-byte GUID belongs to a trusted participant (a reader too).
  bool trustsGuid(const std::uint8_t* guid) const noexcept;
  const std::vector<GuidPrefix>& prefixes() const noexcept { return prefixes_; }

 private:
  std::vector<GuidPrefix> prefixes_;
  std::atomic<bool> fixed_{false};
};

// "01.0f.4b.2a.…" : `n` bytes in hexadecimal, dot-separated (the way Fast DDS prints a GUID).
std::string guidText(const std::uint8_t* bytes, std::size_t n);

}  // namespace singularis::framework::rt
