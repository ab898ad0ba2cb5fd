// The robot application's topic types (components/robot/idl: JointState, JointTorqueCommand,
// ModelState, RegionState with Region, TaskReference, CommandAudit), in the shared library
// singularis_robot_msgs: the generated classes (singularis::msg::JointState, included as
// <singularis/msg/JointState.h>), their TopicTraits, and the registration that the robot plugin
// (and a test or tool that uses the types without the plugin) calls.
#pragma once

#include "singularis/framework/registry.hpp"
#include "singularis/framework/topic_type.hpp"
#include "singularis/msg/CommandAudit.h"
#include "singularis/msg/JointState.h"
#include "singularis/msg/JointTorqueCommand.h"
#include "singularis/msg/ModelState.h"
#include "singularis/msg/RegionState.h"
#include "singularis/msg/TaskReference.h"
#include "singularis_robot_msgs_idl_files.hpp"  // robot_msgs::idlFiles(): the embedded IDL files

#include <vector>

namespace singularis::framework {

SINGULARIS_DECLARE_TOPIC_TYPE(msg::JointState)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::JointTorqueCommand)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::ModelState)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::RegionState)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::TaskReference)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::CommandAudit)

}  // namespace singularis::framework

namespace singularis::robot_msgs {

// The types, in the order of the IDL files.
const std::vector<const framework::TopicType*>& topicTypes();

// Adds every type to the registry (adding them twice does nothing).
void addTopicTypes(framework::ComponentRegistry& registry);

}  // namespace singularis::robot_msgs
