// Where the bridge learns which topics to serve and of which types.
//
// Flow: a writer is discovered (DDS discovery thread) -> record::discoveredTopic(info, filter)
// gives a KnownTopic -> on the server thread the bridge's record::TypeCatalog gives its type: the
// catalog's own (`types`: the framework's and the plugins') or one a deployment described on
// singularis/types. A type still to be described is tried again on a later pass; one that cannot
// be learned is named once in the log and not served. Then a raw reader is created and the
// channel advertised.
#pragma once

#include "singularis/framework/topic_type.hpp"
#include "singularis/record/recorder.hpp"

#include <vector>

namespace singularis::bridge {

struct TopicSource {
  record::TopicFilter filter;                 // which topic names (--topics, --all)
  std::vector<record::KnownTopic> known;      // subscribed from the start (a deployment's topics)
  std::vector<framework::TopicType> types;    // the catalog (as the recorder's)
};

}  // namespace singularis::bridge
