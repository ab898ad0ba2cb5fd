// The names bash completion offers (singularis completion names KIND): see verbs.hpp.
#include "topic_discovery.hpp"
#include "verbs.hpp"

#include "singularis/control/controller.hpp"
#include "singularis/control/scenario.hpp"
#include "singularis/framework/data_paths.hpp"
#include "singularis/framework/participant.hpp"
#include "singularis/framework/topic_type.hpp"
#include "singularis/msg/ComponentStatusPubSubTypes.h"

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <chrono>
#include <set>
#include <thread>

namespace singularis::cli {

namespace {

namespace fdds = eprosima::fastdds::dds;

// Short: completion must answer while the user waits.
constexpr std::chrono::milliseconds kListen{1000};

std::vector<std::string> runningComponents(int domain) {
  framework::ParticipantOptions po;
  po.name = "singularis/completion";
  po.quick_discovery = true;
  framework::DdsParticipant dds(domain, po);
  fdds::Topic* topic = dds.topic("singularis/status", framework::TopicTraits<msg::ComponentStatus>::type());
  fdds::DataReaderQos q = dds.subscriber()->get_default_datareader_qos();
  q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.data_sharing().off();
  fdds::DataReader* reader = dds.subscriber()->create_datareader(topic, q, nullptr, fdds::StatusMask::none());
  std::set<std::string> names;
  const auto until = std::chrono::steady_clock::now() + 2 * kListen;
  while (reader != nullptr && std::chrono::steady_clock::now() < until) {
    msg::ComponentStatus s;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data) names.insert(s.name().to_string());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {names.begin(), names.end()};
}

}  // namespace

std::vector<std::string> completionNames(const std::string& kind, int domain) {
  if (kind == "scenarios") return scenarioNames();
  if (kind == "controllers") return controlLawNames();
  if (kind == "deployments") return framework::shippedDeployments();
  if (kind == "topics") {
    TopicDiscovery discovery(domain, {});
    std::this_thread::sleep_for(kListen);
    std::vector<std::string> names;
    for (const DiscoveredTopic& t : discovery.topics()) names.push_back(t.name);
    return names;
  }
  if (kind == "running-components") return runningComponents(domain);
  return {};
}

}  // namespace singularis::cli
