// What a recording needs so that Foxglove shows the robot: the URDF (an attachment and a
// `/robot_description` message), the joint states by name (`/joint_states`) and the link frames
// (`/tf`). Pure: the MCAP writer, the model library and Eigen; no DDS.
//
// Why these three: Foxglove's 3D panel loads a URDF layer from a topic whose schema is
// std_msgs/String (or from a URL or file), places each link by the transform tree, and takes
// transforms from tf2_msgs/TFMessage (or foxglove.FrameTransforms) messages, looked up by their
// header stamps; the URDF layer itself only adds every joint at its zero position. The joint
// states (sensor_msgs/JointState: names and positions) are what ROS users plot and what the
// panel's joint list reads; the transforms are what moves the links. All three channels are
// `ros2msg` schemas of the ROS 2 types (the .msg text rosbag2 stores, dependencies after `MSG:`
// separators) named as ROS 2 names them (`tf2_msgs/msg/TFMessage`): the 3D panel picks its
// transform, joint-state and URDF topics by these schema names (ros.ts: addRosDataType,
// Urdfs.ts: URDF_TOPIC_SCHEMAS), which an `omgidl` schema cannot carry (its reader resolves the
// root type by its IDL name `tf2_msgs::msg::TFMessage`). The messages are `cdr` (XCDR1 little
// endian, encapsulation 00 01 00 00, the bytes a ROS 2 node would send), like every other channel
// of a Singularis recording (docs/foxglove.md cites the panel's source).
//
// Transforms: one per URDF joint of the chain (a Model keeps every URDF link as a frame, in chain
// order), parent link -> child link, computed with the model library's forward kinematics
// (framePose) at the sample's joint positions: X_parent_child = X_W_parent⁻¹ X_W_child.
#pragma once

#include "singularis/mcap/writer.hpp"
#include "singularis/model/dynamics.hpp"
#include "singularis/model/model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace singularis::record::foxglove {

// Schema names as ROS 2 writes them, and their schema encoding.
inline constexpr const char* kStringType = "std_msgs/msg/String";
inline constexpr const char* kJointStateType = "sensor_msgs/msg/JointState";
inline constexpr const char* kTfMessageType = "tf2_msgs/msg/TFMessage";
inline constexpr const char* kSchemaEncoding = "ros2msg";

// The ros2msg schema texts (the root message, then every message it uses after a line of 80 '='
// and `MSG: pkg/Type`, as rosbag2 writes them).
std::string stringSchema();
std::string jointStateSchema();
std::string tfMessageSchema();

// One transform of a TF message: the child frame in the parent frame, the rotation as a unit
// quaternion (x, y, z, w as ROS writes it).
struct FrameTransform {
  std::string parent, child;
  Vector3d translation = Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

// ROS 2 CDR messages (encapsulation header included); stamps are ns since the Unix epoch,
// written as builtin_interfaces/Time (sec, nanosec). `out` is overwritten.
void encodeString(const std::string& text, std::vector<std::uint8_t>& out);
void encodeJointState(std::uint64_t stamp_ns, const std::vector<std::string>& names, const double* position,
                      const double* velocity, const double* effort, std::size_t n, std::vector<std::uint8_t>& out);
void encodeTfMessage(std::uint64_t stamp_ns, const std::vector<FrameTransform>& transforms,
                     std::vector<std::uint8_t>& out);

// Every URDF joint of the model's chain at q, in chain order: frames[k-1] -> frames[k]. The
// second form reuses `out`'s elements.
std::vector<FrameTransform> chainTransforms(const Model& model, Data& data, const VectorX& q);
void chainTransforms(const Model& model, Data& data, const VectorX& q, std::vector<FrameTransform>& out);

// The messages of the three channels for one robot, as bytes (pure; the recorder writes them to
// MCAP, the bridge to its clients). Not thread-safe: one per thread that encodes.
class RobotMessages {
 public:
  // `urdf_text`: the URDF file's bytes; `model`: the model built from it.
  RobotMessages(Model model, std::string urdf_text);

  const std::vector<std::string>& jointNames() const { return joint_names_; }
  const Model& model() const { return model_; }
  const std::string& urdf() const { return urdf_; }
  // The /robot_description message (std_msgs/msg/String: the URDF text).
  std::vector<std::uint8_t> description() const;
  // /joint_states and /tf of one joint-state sample, both stamped `stamp_ns`; read them with
  // jointStates() and tf() until the next call. Throws std::invalid_argument if `dof` is not the
  // model's. Allocates nothing once the buffers have grown to the robot's size.
  void encode(std::uint64_t stamp_ns, int dof, const double* q, const double* qd, const double* tau);
  const std::vector<std::uint8_t>& jointStates() const { return joint_states_; }
  const std::vector<std::uint8_t>& tf() const { return tf_; }

 private:
  Model model_;
  Data data_;
  std::string urdf_;
  std::vector<std::string> joint_names_;
  VectorX q_;
  std::vector<FrameTransform> transforms_;
  std::vector<std::uint8_t> joint_states_, tf_;
};

// The robot's channels in one MCAP file. open() stores the URDF as an attachment and writes the
// `/robot_description` message; jointState() writes one `/joint_states` and one `/tf` message
// (both stamped `stamp_ns`) for each joint-state sample.
class RobotChannels {
 public:
  // `urdf_text`: the URDF file's bytes; `model`: the model built from it.
  RobotChannels(Model model, std::string urdf_text, std::string urdf_file_name);

  const std::vector<std::string>& jointNames() const { return messages_.jointNames(); }
  const Model& model() const { return messages_.model(); }

  // Registers the schemas and channels, writes the attachment (log and create time `log_time`) and
  // the robot description message (log and publish time `log_time`).
  void open(mcap::Writer& file, std::uint64_t log_time);
  // Throws std::invalid_argument if `dof` is not the model's.
  void jointState(mcap::Writer& file, std::uint64_t log_time, std::uint64_t publish_time, std::uint64_t stamp_ns,
                  int dof, const double* q, const double* qd, const double* tau);

  static constexpr const char* kDescriptionTopic = "/robot_description";
  static constexpr const char* kJointStatesTopic = "/joint_states";
  static constexpr const char* kTfTopic = "/tf";

 private:
  RobotMessages messages_;
  std::string urdf_name_;
  std::uint16_t description_ = 0, joint_states_ = 0, tf_ = 0;
  std::uint32_t joint_states_seq_ = 0, tf_seq_ = 0;
};

}  // namespace singularis::record::foxglove
