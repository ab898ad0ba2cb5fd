#include "singularis/record/foxglove.hpp"

#include <cstring>
#include <stdexcept>

namespace singularis::record::foxglove {
namespace {

// The ROS 2 message definitions (ros2msg, as rosbag2 stores them: the root's text, then each
// message it uses after a separator line and `MSG: pkg/Type`). Types are written with their
// package (geometry_msgs/Vector3) so that no reader has to resolve a bare name.
const char* const kSeparator = "================================================================================\n";
const char* const kTimeMsg = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const char* const kHeaderMsg = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";

std::string dependency(const char* text) { return std::string("\n") + kSeparator + text; }

const std::uint8_t kCdrLittleEndian[4] = {0x00, 0x01, 0x00, 0x00};

// XCDR1 little endian as ROS 2 writes it: alignment counts from the end of the 4-byte
// encapsulation header.
class Cdr {
 public:
  explicit Cdr(std::vector<std::uint8_t>& out) : b_(out) {
    b_.clear();
    for (std::uint8_t byte : kCdrLittleEndian) b_.push_back(byte);
  }
  void u32(std::uint32_t v) { put(&v, 4); }
  void i32(std::int32_t v) { put(&v, 4); }
  void f64(double v) { put(&v, 8); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  void time(std::uint64_t ns) {
    i32(static_cast<std::int32_t>(ns / 1000000000ULL));
    u32(static_cast<std::uint32_t>(ns % 1000000000ULL));
  }

 private:
  void put(const void* v, std::size_t n) {  // little-endian host (x86-64, aarch64)
    while ((b_.size() - 4) % n != 0) b_.push_back(0);
    const auto* p = static_cast<const std::uint8_t*>(v);
    b_.insert(b_.end(), p, p + n);
  }
  std::vector<std::uint8_t>& b_;
};

}  // namespace

std::string stringSchema() { return "string data\n"; }

std::string jointStateSchema() {
  return std::string("std_msgs/Header header\n"
                     "string[] name\n"
                     "float64[] position\n"
                     "float64[] velocity\n"
                     "float64[] effort\n") +
         dependency(kHeaderMsg) + dependency(kTimeMsg);
}

std::string tfMessageSchema() {
  return std::string("geometry_msgs/TransformStamped[] transforms\n") +
         dependency("MSG: geometry_msgs/TransformStamped\n"
                    "std_msgs/Header header\n"
                    "string child_frame_id\n"
                    "geometry_msgs/Transform transform\n") +
         dependency(kHeaderMsg) + dependency(kTimeMsg) +
         dependency("MSG: geometry_msgs/Transform\n"
                    "geometry_msgs/Vector3 translation\n"
                    "geometry_msgs/Quaternion rotation\n") +
         dependency("MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n") +
         dependency("MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n");
}

void encodeString(const std::string& text, std::vector<std::uint8_t>& out) {
  Cdr c(out);
  c.str(text);
}

void encodeJointState(std::uint64_t stamp_ns, const std::vector<std::string>& names, const double* position,
                      const double* velocity, const double* effort, std::size_t n, std::vector<std::uint8_t>& out) {
  if (names.size() != n) throw std::invalid_argument("encodeJointState: " + std::to_string(names.size()) +
                                                     " names for " + std::to_string(n) + " joints");
  Cdr c(out);
  c.time(stamp_ns);
  c.str("");
  c.u32(static_cast<std::uint32_t>(n));
  for (const std::string& s : names) c.str(s);
  for (const double* v : {position, velocity, effort}) {
    c.u32(v ? static_cast<std::uint32_t>(n) : 0u);
    if (v)
      for (std::size_t i = 0; i < n; ++i) c.f64(v[i]);
  }
}

void encodeTfMessage(std::uint64_t stamp_ns, const std::vector<FrameTransform>& transforms,
                     std::vector<std::uint8_t>& out) {
  Cdr c(out);
  c.u32(static_cast<std::uint32_t>(transforms.size()));
  for (const FrameTransform& t : transforms) {
    c.time(stamp_ns);
    c.str(t.parent);
    c.str(t.child);
    for (int i = 0; i < 3; ++i) c.f64(t.translation[i]);
    c.f64(t.rotation.x());
    c.f64(t.rotation.y());
    c.f64(t.rotation.z());
    c.f64(t.rotation.w());
  }
}

void chainTransforms(const Model& model, Data& data, const VectorX& q, std::vector<FrameTransform>& out) {
  const std::size_t n = model.frames.empty() ? 0 : model.frames.size() - 1;
  out.resize(n);
  if (n == 0) return;
  Pose X_W_parent = framePose(model, data, q, 0);
  for (std::size_t k = 1; k <= n; ++k) {
    const Pose X_W_child = framePose(model, data, q, static_cast<int>(k));
    const Pose X_parent_child = X_W_parent.inverse() * X_W_child;
    FrameTransform& t = out[k - 1];
    t.parent = model.frames[k - 1].name;  // no allocation once assigned (same names every time)
    t.child = model.frames[k].name;
    t.translation = X_parent_child.p;
    t.rotation = Eigen::Quaterniond(X_parent_child.R).normalized();
    X_W_parent = X_W_child;
  }
}

std::vector<FrameTransform> chainTransforms(const Model& model, Data& data, const VectorX& q) {
  std::vector<FrameTransform> out;
  chainTransforms(model, data, q, out);
  return out;
}

RobotMessages::RobotMessages(Model model, std::string urdf_text)
    : model_(std::move(model)), data_(model_), urdf_(std::move(urdf_text)), q_(VectorX::Zero(model_.dof())) {
  for (const Body& b : model_.bodies) joint_names_.push_back(b.joint_name);
}

std::vector<std::uint8_t> RobotMessages::description() const {
  std::vector<std::uint8_t> out;
  encodeString(urdf_, out);
  return out;
}

void RobotMessages::encode(std::uint64_t stamp_ns, int dof, const double* q, const double* qd, const double* tau) {
  const int n = model_.dof();
  if (dof != n)
    throw std::invalid_argument("a joint state of " + std::to_string(dof) + " joints for the " + std::to_string(n) +
                                "-joint robot '" + model_.name + "'");
  for (int i = 0; i < n; ++i) q_[i] = q[i];
  encodeJointState(stamp_ns, joint_names_, q, qd, tau, static_cast<std::size_t>(n), joint_states_);
  chainTransforms(model_, data_, q_, transforms_);
  encodeTfMessage(stamp_ns, transforms_, tf_);
}

RobotChannels::RobotChannels(Model model, std::string urdf_text, std::string urdf_file_name)
    : messages_(std::move(model), std::move(urdf_text)), urdf_name_(std::move(urdf_file_name)) {}

void RobotChannels::open(mcap::Writer& file, std::uint64_t log_time) {
  mcap::Attachment a;
  a.log_time = a.create_time = log_time;
  a.name = urdf_name_;
  a.media_type = "application/xml";
  a.data = messages_.urdf();
  file.add_attachment(a);
  const auto s_string = file.add_schema(kStringType, kSchemaEncoding, stringSchema());
  const auto s_joints = file.add_schema(kJointStateType, kSchemaEncoding, jointStateSchema());
  const auto s_tf = file.add_schema(kTfMessageType, kSchemaEncoding, tfMessageSchema());
  const mcap::KeyValueMap derived{{"derived_from", "the deployment's joint states (singularis record)"}};
  description_ =
      file.add_channel(s_string, kDescriptionTopic, "cdr", {{"robot", messages_.model().name}, {"urdf", urdf_name_}});
  joint_states_ = file.add_channel(s_joints, kJointStatesTopic, "cdr", derived);
  tf_ = file.add_channel(s_tf, kTfTopic, "cdr", derived);
  const std::vector<std::uint8_t> d = messages_.description();
  file.write(description_, 0, log_time, log_time, d.data(), d.size());
}

void RobotChannels::jointState(mcap::Writer& file, std::uint64_t log_time, std::uint64_t publish_time,
                               std::uint64_t stamp_ns, int dof, const double* q, const double* qd, const double* tau) {
  messages_.encode(stamp_ns, dof, q, qd, tau);
  file.write(joint_states_, joint_states_seq_++, log_time, publish_time, messages_.jointStates().data(),
             messages_.jointStates().size());
  file.write(tf_, tf_seq_++, log_time, publish_time, messages_.tf().data(), messages_.tf().size());
}

}  // namespace singularis::record::foxglove
