// Topic types known to the framework, by name.
//
// A port has a topic type: the C++ class that fastddsgen generated from the IDL (for instance
// singularis::msg::JointState), named in the deployment XML by its short name ("JointState"). The
// framework keeps, per type, what it needs to create DDS entities and to stamp samples; components
// see only the generated C++ class. The framework's own types (idl/) are built in; a plugin
// registers its own (see topic_type_support.hpp), as the robot plugin does for JointState and the
// rest of the application's types.
#pragma once

#include "singularis/msg/ComponentStatus.h"
#include "singularis/msg/ControllerSwitch.h"
#include "singularis/msg/ProcessState.h"
#include "singularis/msg/TypeDescription.h"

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
  // The largest serialized sample, bytes, encapsulation included (the PubSubType's m_typeSize):
  // what a raw reader or writer of the type (record::RawType) sizes its payloads from.
  std::uint32_t max_serialized_size = 0;
  // The self-contained omgidl text of the type: its IDL file with the files it includes resolved
  // (singularis::msg::idlText), what a recorder writes as the channel's schema.
  std::string idl;
};

// TopicTraits<T>::type() is the TopicType of the generated class T.
template <class T>
struct TopicTraits;

#define SINGULARIS_DECLARE_TOPIC_TYPE(CLASS)                 \
  template <>                                                \
  struct TopicTraits<CLASS> {                                \
    static const ::singularis::framework::TopicType& type(); \
  };

SINGULARIS_DECLARE_TOPIC_TYPE(msg::ComponentStatus)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::SwitchRequest)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::SwitchReply)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::LoadRequest)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::LoadReply)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::ProcessState)
SINGULARIS_DECLARE_TOPIC_TYPE(msg::TypeDescription)

// The framework's own types (those of idl/), in the order of the IDL files: every
// ComponentRegistry starts with them.
const std::vector<const TopicType*>& builtinTopicTypes();

}  // namespace singularis::framework
