// What the recording verbs share: the topics of a deployment as the recorder subscribes to them,
// and the deployment's description stored in a recording (for singularis analyze).
#pragma once

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/mcap/types.hpp"
#include "singularis/record/recorder.hpp"

#include <optional>
#include <string>
#include <vector>

namespace singularis::cli {

struct DeploymentTopics {
  std::vector<record::KnownTopic> topics;  // every declared topic with a writer, its writers' reliability
  mcap::Metadata metadata;                 // "singularis.deployment": file, name, time mode, scenario, controller
  int domain = 0;
  // A realtime deployment's recorder keeps its pace one priority below it (observerScheduling).
  std::optional<framework::SchedulingSpec> scheduling;
  framework::Deployment deployment;  // as validated (its <security>, for the recorder's identity)
  // The robot, as the robot components resolve it: the scenario's <robot urdf>, else the
  // deployment-wide `urdf` parameter, else the shipped PUMA 560 (absolute path).
  std::string urdf;
  // The measured joint states: the JointState topic written by an output port named `state` (the
  // plant's), else a JointState topic named "joint_state"; empty when there is none.
  std::string joint_state_topic;
};

// Validates the deployment (a file, or the name of a shipped one: deploymentFile; errors:
// UsageError with the diagnostics), loading its plugins into `registry`, whose topic types are
// then the recorder's catalog.
DeploymentTopics deploymentTopics(const std::string& file_or_name, std::optional<int> domain,
                                  framework::ComponentRegistry& registry);

// A deployment named on the command line: a file, or the name of a shipped one
// (framework::findDeployment). Throws UsageError.
std::string deploymentFile(const std::string& file_or_name);

// "--topics A,B" (names; entries with * ? [ are globs).
record::TopicFilter parseTopicFilter(const std::string& list);

}  // namespace singularis::cli
