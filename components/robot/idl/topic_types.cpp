#include "singularis/robot_msgs/topic_types.hpp"

#include "singularis/framework/topic_type_support.hpp"
#include "singularis/msg/CommandAuditPubSubTypes.h"
#include "singularis/msg/JointStatePubSubTypes.h"
#include "singularis/msg/JointTorqueCommandPubSubTypes.h"
#include "singularis/msg/ModelStatePubSubTypes.h"
#include "singularis/msg/RegionStatePubSubTypes.h"
#include "singularis/msg/TaskReferencePubSubTypes.h"

namespace singularis::framework {

#define SINGULARIS_DEFINE_TOPIC_TYPE(NAME)                                                               \
  const TopicType& TopicTraits<msg::NAME>::type() {                                                      \
    static const TopicType t = makeTopicType<msg::NAME, msg::NAME##PubSubType>(#NAME, robot_msgs::idlFiles()); \
    return t;                                                                                            \
  }

SINGULARIS_DEFINE_TOPIC_TYPE(JointState)
SINGULARIS_DEFINE_TOPIC_TYPE(JointTorqueCommand)
SINGULARIS_DEFINE_TOPIC_TYPE(ModelState)
SINGULARIS_DEFINE_TOPIC_TYPE(RegionState)
SINGULARIS_DEFINE_TOPIC_TYPE(TaskReference)
SINGULARIS_DEFINE_TOPIC_TYPE(CommandAudit)

#undef SINGULARIS_DEFINE_TOPIC_TYPE

}  // namespace singularis::framework

namespace singularis::robot_msgs {

const std::vector<const framework::TopicType*>& topicTypes() {
  using framework::TopicTraits;
  static const std::vector<const framework::TopicType*> types = {
      &TopicTraits<msg::JointState>::type(),    &TopicTraits<msg::JointTorqueCommand>::type(),
      &TopicTraits<msg::ModelState>::type(),    &TopicTraits<msg::RegionState>::type(),
      &TopicTraits<msg::TaskReference>::type(), &TopicTraits<msg::CommandAudit>::type(),
  };
  return types;
}

void addTopicTypes(framework::ComponentRegistry& registry) {
  for (const framework::TopicType* t : topicTypes()) registry.addTopicType(*t);
}

}  // namespace singularis::robot_msgs
