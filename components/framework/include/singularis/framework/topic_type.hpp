// Topic types known to the framework, by name.
//
// A port has a topic type: the C++ class that fastddsgen generated from the IDL (for instance
// singularis::msg::JointState), named in the deployment XML by its short name ("JointState"). The
// framework keeps, per type, what it needs to create DDS entities and to stamp samples; components
// see only the generated C++ class. Every type of idl/ is built in; a plugin can register its own
// (see topic_type_support.hpp).
#pragma once

#include "singularis/msg/ComponentStatus.h"
#include "singularis/msg/ControllerSwitch.h"
#include "singularis/msg/JointState.h"
#include "singularis/msg/JointTorqueCommand.h"
#include "singularis/msg/ModelState.h"
#include "singularis/msg/ProcessState.h"
#include "singularis/msg/RegionState.h"
#include "singularis/msg/TaskReference.h"
#include "singularis/msg/TrajectoryGoal.h"

#include <cstdint>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace singularis::framework {

struct TopicType {
  std::string name;             // short name, as written in the deployment XML: "JointState"
  std::string dds_name;         // the DDS type name: "singularis::msg::JointState"
  std::size_t sample_size = 0;  // sizeof the C++ class
  // A new TopicDataType for this type (the caller owns it; DDS TypeSupport takes it).
  eprosima::fastdds::dds::TopicDataType* (*make_support)() = nullptr;
  // Read and write the CycleStamp of a sample (every Singularis type starts with one).
  std::uint64_t (*cycle_of)(const void* sample) = nullptr;
  double (*time_of)(const void* sample) = nullptr;
  void (*set_stamp)(void* sample, std::uint64_t cycle, double time) = nullptr;
  // Copies one sample onto another (delivery between components of one executor thread).
  void (*copy)(void* to, const void* from) = nullptr;
  // Whether the type is fixed-size (DDS data-sharing needs it).
  bool bounded = false;
};

// TopicTraits<T>::type() is the TopicType of the generated class T.
template <class T>
struct TopicTraits;

#define SINGULARIS_DECLARE_TOPIC_TYPE(CLASS)                 \
  template <>                                                \
  struct TopicTraits<CLASS> {                                \
    static const ::singularis::framework::TopicType& type(); \
  };

SINGULARIS_DECLARE_TOPIC_TYPE(msg::JointState)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::JointTorqueCommand)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::ModelState)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::RegionState)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::TaskReference)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::TrajectoryGoal)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::ComponentStatus)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::SwitchRequest)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::SwitchReply)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::LoadRequest)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::LoadReply)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::CommandAudit)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::ProcessState)

// The types of idl/, in the order of the IDL files.
const std::vector<const TopicType*>& builtinTopicTypes();

}  // namespace singularis::framework
