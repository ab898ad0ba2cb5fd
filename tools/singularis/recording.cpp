#include "recording.hpp"

#include "args.hpp"

#include "singularis/framework/data_paths.hpp"
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/scheduling.hpp"
#include "singularis/control/scenario.hpp"
#include "singularis/model/model.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace singularis::cli {

std::string deploymentFile(const std::string& file_or_name) {
  try {
    return framework::findDeployment(file_or_name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

DeploymentTopics deploymentTopics(const std::string& file_or_name, std::optional<int> domain,
                                  framework::ComponentRegistry& registry) {
  framework::ValidateOptions vo;
  vo.domain = domain;
  const std::string file = deploymentFile(file_or_name);
  const framework::ValidationResult v = framework::validateDeployment(file, registry, vo);
  if (!v.ok()) throw UsageError(v.diagnostics.format());
  const framework::Deployment& d = v.deployment;
  DeploymentTopics out;
  out.domain = domain ? *domain : d.domain;
  out.scheduling = framework::observerScheduling(d);
  for (const framework::TopicSpec& t : d.topics) {
    const auto writers = d.endpoints(t.name, framework::PortDirection::kOutput);
    if (writers.empty()) continue;
    // Validation loaded the deployment's plugins: every declared type is in the registry.
    const framework::TopicType* type = registry.findTopicType(t.type);
    if (type == nullptr) continue;
    record::KnownTopic k;
    k.name = t.name;
    k.dds_type = type->dds_name;
    k.reliable = true;
    for (const auto& e : writers) {
      framework::EndpointQos q;
      if (v.profiles.writerQos(e.binding->qos, q) && q.reliability == framework::EndpointQos::Reliability::kBestEffort)
        k.reliable = false;
    }
    out.topics.push_back(k);
  }
  out.metadata.name = "singularis.deployment";
  auto& md = out.metadata.metadata;
  md["file"] = std::filesystem::absolute(file).string();
  md["name"] = d.name;
  md["time_mode"] = d.time_mode == framework::TimeMode::kLockstep ? "lockstep" : "realtime";
  md["domain"] = std::to_string(out.domain);
  // The deployment-wide parameters (the scenario, for singularis analyze), values as written.
  for (const framework::ParamSetting& s : d.params) md["param." + s.name] = s.value;
  for (const framework::ParamSetting& s : d.params)
    if (s.name == "scenario") {
      // As the components resolve it: a path relative to the deployment's directory, or a name.
      const std::filesystem::path rel = framework::resolveDataPath(d.base_dir, s.value);
      md["scenario"] = s.value.find('/') != std::string::npos && std::filesystem::exists(rel) ? rel.string() : s.value;
    }
  // The robot: the scenario names it, else the deployment-wide urdf parameter, else the default.
  std::string scenario_param, urdf_param;
  for (const framework::ParamSetting& s : d.params) {
    if (s.name == "scenario") scenario_param = s.value;
    if (s.name == "urdf") urdf_param = s.value;
  }
  const auto resolve = [&](const std::string& v) {
    const std::filesystem::path p(v);
    return p.is_absolute() ? v : std::filesystem::path(framework::resolveDataPath(d.base_dir, v)).lexically_normal().string();
  };
  if (!scenario_param.empty()) {
    const std::string rel = resolve(scenario_param);
    out.urdf = loadScenario(scenario_param.find('/') != std::string::npos && std::filesystem::exists(rel) ? rel : scenario_param).urdf;
  } else {
    out.urdf = urdf_param.empty() ? defaultUrdfPath() : resolve(urdf_param);
  }
  md["robot_urdf"] = out.urdf;
  for (const framework::TopicSpec& t : d.topics) {
    const framework::TopicType* type = registry.findTopicType(t.type);
    if (type == nullptr || type->dds_name != "singularis::msg::JointState") continue;
    for (const auto& e : d.endpoints(t.name, framework::PortDirection::kOutput))
      if (e.binding->port == "state" && out.joint_state_topic.empty()) out.joint_state_topic = t.name;
  }
  if (out.joint_state_topic.empty())
    for (const framework::TopicSpec& t : d.topics)
      if (t.name == "joint_state") out.joint_state_topic = t.name;
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  md["xml"] = text.str();
  out.deployment = d;
  return out;
}

}  // namespace singularis::cli
