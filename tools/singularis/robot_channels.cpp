#include "robot_channels.hpp"

#include "args.hpp"

#include "singularis/msg/JointStatePubSubTypes.h"

#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace singularis::cli {

struct JointStateDecoder::Impl {
  msg::JointStatePubSubType type;
  msg::JointState sample;
  eprosima::fastrtps::rtps::SerializedPayload_t payload{type.m_typeSize};
};

JointStateDecoder::JointStateDecoder() : impl_(std::make_unique<Impl>()) {}
JointStateDecoder::~JointStateDecoder() = default;

bool JointStateDecoder::decode(const std::uint8_t* data, std::size_t size) {
  Impl& m = *impl_;
  if (size > m.payload.max_size) m.payload.reserve(static_cast<std::uint32_t>(size));
  std::memcpy(m.payload.data, data, size);
  m.payload.length = static_cast<std::uint32_t>(size);
  return m.type.deserialize(&m.payload, &m.sample);
}

int JointStateDecoder::dof() const { return impl_->sample.dof(); }
const double* JointStateDecoder::q() const { return impl_->sample.q().data(); }
const double* JointStateDecoder::qd() const { return impl_->sample.qd().data(); }
const double* JointStateDecoder::tauApplied() const { return impl_->sample.tau_applied().data(); }

namespace {

std::string readUrdf(const std::string& urdf_path) {
  // A device (/dev/zero), a FIFO, a directory or a huge file is refused before it is read, as by
  // buildModelFromUrdfFile.
  if (const std::string no = fileRefusal(urdf_path, 32u << 20, "a URDF file"); !no.empty())
    throw UsageError("--urdf " + no);
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) throw UsageError("cannot read the robot's URDF '" + urdf_path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::shared_ptr<record::foxglove::RobotMessages> loadRobotMessages(const std::string& urdf_path) {
  std::string text = readUrdf(urdf_path);
  Model model = buildModelFromUrdfString(text, urdf_path);
  return std::make_shared<record::foxglove::RobotMessages>(std::move(model), std::move(text));
}

void addRobotChannels(record::RecorderOptions& options, const std::string& urdf_path,
                      const std::string& joint_state_topic) {
  const std::string text = readUrdf(urdf_path);
  auto robot = std::make_shared<record::foxglove::RobotChannels>(buildModelFromUrdfString(text, urdf_path), text,
                                                                 "robot.urdf");
  options.on_open = [robot](mcap::Writer& file, std::uint64_t log_time) { robot->open(file, log_time); };
  if (joint_state_topic.empty()) return;
  auto decoder = std::make_shared<JointStateDecoder>();
  auto skipped = std::make_shared<std::uint64_t>(0);
  // A sample that does not decode, or is not of this robot, is left out of /joint_states and /tf
  // (it stays on its own channel); the first is reported, once. Nothing here throws.
  options.on_sample = [=](mcap::Writer& file, const std::string& topic, const std::uint8_t* data, std::size_t size,
                          std::uint64_t log_time, std::uint64_t publish_time) {
    if (topic != joint_state_topic) return;
    const bool decoded = decoder->decode(data, size);
    if (!decoded || decoder->dof() != robot->model().dof()) {
      if ((*skipped)++ == 0)
        std::cerr << "singularis record: warning: a sample of '" << topic << "' "
                  << (decoded ? "has " + std::to_string(decoder->dof()) + " joints, the robot " +
                                    std::to_string(robot->model().dof())
                              : std::string("does not decode as a JointState"))
                  << "; /joint_states and /tf leave such samples out\n";
      return;
    }
    robot->jointState(file, log_time, publish_time, log_time, decoder->dof(), decoder->q(), decoder->qd(),
                      decoder->tauApplied());
  };
}

}  // namespace singularis::cli
