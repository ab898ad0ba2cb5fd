// The topic types a subscriber of raw samples can describe (the recorder, singularis topic echo
// and hz, the live bridge): its catalog (a registry's types: the framework's and those of the
// plugins it loaded) and the types the deployments on the domain advertise on "singularis/types"
// (framework/type_advertisement.hpp), learned at run time with no flag.
//
// What is received is data, never code, and is not trusted blindly: a description is accepted
// only if its type name is a scoped IDL name, its IDL text parses (components/cdr's omgidl parser
// under cdr::Limits: size, tokens, nesting, array elements) and defines that struct, and the
// struct has a size bound of at most kMaxLearnedSampleSize (computed from the text, not taken from
// the description: the raw readers size their payloads from it; an unbounded type gets
// kUnboundedSampleSize). A type of the catalog is never replaced by a learned one; a second,
// different text for a learned type is ignored with a warning. At most kMaxLearnedTypes types.
// Every refusal is one line in problems() (and the log), once per type and writer.
//
// Threads: the type reader's listener (a DDS thread) parses and adds; find() and lookup() may be
// called from any thread (one mutex; a returned pointer stays valid for the catalog's lifetime).
#pragma once

#include "singularis/framework/topic_type.hpp"

#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace singularis::framework {
class DdsParticipant;
}

namespace singularis::record {

inline constexpr std::uint32_t kMaxLearnedSampleSize = 16u << 20;  // bytes
inline constexpr std::uint32_t kUnboundedSampleSize = 64u << 10;   // payload a raw reader starts with
inline constexpr std::size_t kMaxLearnedTypes = 1024;

struct TypeCatalogOptions {
  // How long after a type was first asked for (lookup()) it may still be learned: a topic's
  // writer and the description of its type come from the same participant, usually within
  // milliseconds; on a loaded machine, later.
  double learn_wait_s = 5.0;
  std::ostream* log = nullptr;  // warnings (default std::cerr), prefixed with `who`
  std::string who = "singularis";  // "singularis record", ...
};

// Where a type's description came from.
struct LearnedType {
  framework::TopicType type;
  std::string deployment, process;  // as the description says
  std::string writer_guid;          // the writer of the description
};

class TypeCatalog {
 public:
  explicit TypeCatalog(std::vector<framework::TopicType> known, TypeCatalogOptions options = {});
  ~TypeCatalog();
  TypeCatalog(const TypeCatalog&) = delete;
  TypeCatalog& operator=(const TypeCatalog&) = delete;

  // Subscribes to the type topic on `participant` (its subscriber; reliable, transient-local: the
  // descriptions written before are received too). False, with a warning, when Fast DDS refuses
  // the reader (DDS Security: an identity that may not read the topic): only the catalog's types
  // are known then. Throws std::runtime_error for the topic. Call stop() (or destroy the catalog)
  // before the participant is deleted.
  bool learnFrom(framework::DdsParticipant& participant);
  // Deletes the type reader; idempotent.
  void stop();

  // The type of that DDS name: the catalog's, else a learned one; nullptr if not known (yet).
  const framework::TopicType* find(const std::string& dds_name) const;

  enum class Lookup { kKnown, kWaiting, kUnknown };
  // As find(), and whether an unknown type may still be learned: kWaiting until learn_wait_s after
  // the first lookup of this name, then kUnknown. `type` is set for kKnown.
  Lookup lookup(const std::string& dds_name, const framework::TopicType*& type);
  // Blocks until the type is known or `timeout_s` passed (nullptr then).
  const framework::TopicType* waitFor(const std::string& dds_name, double timeout_s) const;

  // Why a topic of an unknown type is not decoded, for `who`'s message.
  std::string unknownReason(const std::string& dds_name) const;
  // Learned types so far, and what was refused.
  std::vector<LearnedType> learned() const;
  std::vector<std::string> problems() const;

  // Checks a description as the listener does (exposed for the tests): the type it describes, or
  // nullopt with `why`.
  static std::optional<framework::TopicType> checkDescription(const std::string& type_name, const std::string& idl,
                                                              std::string& why);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace singularis::record
