#include "singularis/framework/topic_type.hpp"

#include "singularis/framework/topic_type_support.hpp"
#include "singularis/msg/ComponentStatusPubSubTypes.h"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"
#include "singularis/msg/JointStatePubSubTypes.h"
#include "singularis/msg/JointTorqueCommandPubSubTypes.h"
#include "singularis/msg/ModelStatePubSubTypes.h"
#include "singularis/msg/ProcessStatePubSubTypes.h"
#include "singularis/msg/RegionStatePubSubTypes.h"
#include "singularis/msg/TaskReferencePubSubTypes.h"
#include "singularis/msg/TrajectoryGoalPubSubTypes.h"

namespace singularis::framework {

#define SINGULARIS_DEFINE_TOPIC_TYPE(NAME)                                             \
  const TopicType& TopicTraits<msg::NAME>::type() {                                    \
    static const TopicType t = makeTopicType<msg::NAME, msg::NAME##PubSubType>(#NAME); \
    return t;                                                                          \
  }

SINGULARIS_DEFINE_TOPIC_TYPE(JointState)
SINGULARIS_DEFINE_TOPIC_TYPE(JointTorqueCommand)
SINGULARIS_DEFINE_TOPIC_TYPE(ModelState)
SINGULARIS_DEFINE_TOPIC_TYPE(RegionState)
SINGULARIS_DEFINE_TOPIC_TYPE(TaskReference)
SINGULARIS_DEFINE_TOPIC_TYPE(TrajectoryGoal)
SINGULARIS_DEFINE_TOPIC_TYPE(ComponentStatus)
SINGULARIS_DEFINE_TOPIC_TYPE(SwitchRequest)
SINGULARIS_DEFINE_TOPIC_TYPE(SwitchReply)
SINGULARIS_DEFINE_TOPIC_TYPE(LoadRequest)
SINGULARIS_DEFINE_TOPIC_TYPE(LoadReply)
SINGULARIS_DEFINE_TOPIC_TYPE(CommandAudit)
SINGULARIS_DEFINE_TOPIC_TYPE(ProcessState)

#undef SINGULARIS_DEFINE_TOPIC_TYPE

const std::vector<const TopicType*>& builtinTopicTypes() {
  static const std::vector<const TopicType*> types = {
      &TopicTraits<msg::JointState>::type(),      &TopicTraits<msg::JointTorqueCommand>::type(),
      &TopicTraits<msg::ModelState>::type(),      &TopicTraits<msg::RegionState>::type(),
      &TopicTraits<msg::TaskReference>::type(),   &TopicTraits<msg::TrajectoryGoal>::type(),
      &TopicTraits<msg::ComponentStatus>::type(), &TopicTraits<msg::SwitchRequest>::type(),
      &TopicTraits<msg::SwitchReply>::type(),     &TopicTraits<msg::LoadRequest>::type(),
      &TopicTraits<msg::LoadReply>::type(),       &TopicTraits<msg::CommandAudit>::type(),
      &TopicTraits<msg::ProcessState>::type(),
  };
  return types;
}

}  // namespace singularis::framework
