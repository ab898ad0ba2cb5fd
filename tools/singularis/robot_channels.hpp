// The robot's Foxglove channels (record::foxglove): the adapter that decodes the deployment's
// joint states with the generated type and hands them over, to the recorder (addRobotChannels)
// and to the bridge (bridge_command.cpp).
#pragma once

#include "singularis/record/foxglove.hpp"
#include "singularis/record/recorder.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace singularis::cli {

// Makes the recorder write the URDF (attachment and /robot_description), and /joint_states and /tf
// from every sample of `joint_state_topic` (stamped with the sample's log time). Throws UsageError
// when the URDF cannot be read or built.
void addRobotChannels(record::RecorderOptions& options, const std::string& urdf_path,
                      const std::string& joint_state_topic);

// The robot's messages for the URDF file at `urdf_path` (UsageError when it cannot be read or built).
std::shared_ptr<record::foxglove::RobotMessages> loadRobotMessages(const std::string& urdf_path);

// Decodes the raw bytes of a JointState sample (encapsulation + CDR, as DDS delivers them) with
// the generated type. Not thread-safe (one per thread). Allocates nothing once warm.
class JointStateDecoder {
 public:
  JointStateDecoder();
  ~JointStateDecoder();
  JointStateDecoder(const JointStateDecoder&) = delete;
  JointStateDecoder& operator=(const JointStateDecoder&) = delete;
  // False if the bytes do not decode as a JointState.
  bool decode(const std::uint8_t* data, std::size_t size);
  int dof() const;
  const double* q() const;
  const double* qd() const;
  const double* tauApplied() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace singularis::cli
