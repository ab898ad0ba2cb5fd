// Where the bridge learns which topics to serve and of which types: the one place a type source
// plugs in. Today the catalog (the framework's types and the plugins'); a source that learns
// types from the wire sets `resolve` and calls Bridge::retryUnresolved() when it learns one.
//
// Flow: a writer is discovered (DDS discovery thread) -> record::discoveredTopic(info, filter)
// gives a KnownTopic -> on the server thread, resolve(topic) gives its TopicType (name, IDL text,
// type support) -> a raw reader is created and the channel advertised. A topic whose type cannot
// be resolved is kept, named once in the log, and tried again on retryUnresolved().
#pragma once

#include "singularis/framework/topic_type.hpp"
#include "singularis/record/recorder.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace singularis::bridge {

struct TopicSource {
  record::TopicFilter filter;                 // which topic names (--topics, --all)
  std::vector<record::KnownTopic> known;      // subscribed from the start (a deployment's topics)
  std::vector<framework::TopicType> types;    // the catalog (as the recorder's)
  // The type of a topic; nullopt: not known (yet). Empty function: the catalog, by DDS type name.
  std::function<std::optional<framework::TopicType>(const record::KnownTopic&)> resolve;

  std::optional<framework::TopicType> typeOf(const record::KnownTopic& t) const;
};

}  // namespace singularis::bridge
