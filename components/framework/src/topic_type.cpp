#include "singularis/framework/topic_type.hpp"

#include "singularis/framework/topic_type_support.hpp"
#include "singularis/msg/ComponentStatusPubSubTypes.h"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"
#include "singularis/msg/ProcessStatePubSubTypes.h"
#include "singularis/msg/TypeDescriptionPubSubTypes.h"

namespace singularis::framework {

#define SINGULARIS_DEFINE_TOPIC_TYPE(NAME)                                                               \
  const TopicType& TopicTraits<msg::NAME>::type() {                                                      \
    static const TopicType t = makeTopicType<msg::NAME, msg::NAME##PubSubType>(#NAME, msg::frameworkIdlFiles()); \
    return t;                                                                                            \
  }

SINGULARIS_DEFINE_TOPIC_TYPE(ComponentStatus)
SINGULARIS_DEFINE_TOPIC_TYPE(SwitchRequest)
SINGULARIS_DEFINE_TOPIC_TYPE(SwitchReply)
SINGULARIS_DEFINE_TOPIC_TYPE(LoadRequest)
SINGULARIS_DEFINE_TOPIC_TYPE(LoadReply)
SINGULARIS_DEFINE_TOPIC_TYPE(ProcessState)
SINGULARIS_DEFINE_TOPIC_TYPE(TypeDescription)

#undef SINGULARIS_DEFINE_TOPIC_TYPE

const std::vector<const TopicType*>& builtinTopicTypes() {
  static const std::vector<const TopicType*> types = {
      &TopicTraits<msg::ComponentStatus>::type(), &TopicTraits<msg::SwitchRequest>::type(),
      &TopicTraits<msg::SwitchReply>::type(),     &TopicTraits<msg::LoadRequest>::type(),
      &TopicTraits<msg::LoadReply>::type(),       &TopicTraits<msg::ProcessState>::type(),
      &TopicTraits<msg::TypeDescription>::type(),
  };
  return types;
}

}  // namespace singularis::framework
