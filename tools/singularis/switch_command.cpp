// singularis switch: asks a running deployment to switch controllers, over DDS, or to load one.
//
//   singularis switch --activate NAME [--deactivate NAME] [--strict|--best-effort] [--timeout S]
//                     [--domain N] [--deployment NAME]
//   singularis switch --load FILE.xml --process NAME [--library LIB] [--timeout S] [--domain N]
//                     [--deployment NAME]
//
// --load writes one LoadRequest on singularis/switch/load with the <component> fragment of
// FILE.xml (state="inactive", group="..."): the process validates it against the running
// deployment, instantiates, configures and connects it, inactive in its switch group, and replies
// on singularis/switch/load_reply; --activate NAME then switches to it. Exit status 0 when loaded,
// 1 when refused (the reason is printed) or no reply came, 2 for a bad command line.
//
// Writes one SwitchRequest on singularis/switch/request (idl/ControllerSwitch.idl) and waits for
// the SwitchReply with its request id on singularis/switch/reply: any DDS application can do the
// same. NAME may be a comma-separated list (one member per switch group). Exit status: 0 when the
// switch was done; 1 when it was refused (the reason is printed), no deployment answered, or the
// reply did not come in time; 2 for a bad command line.
#include "args.hpp"
#include "commands.hpp"

#include "singularis/framework/runtime.hpp"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace singularis::cli {
namespace {
namespace fdds = eprosima::fastdds::dds;
namespace msg = singularis::msg;
using Clock = std::chrono::steady_clock;

std::vector<std::string> splitNames(const std::string& text, const std::string& option) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty() || name.size() > msg::NAME_LENGTH)
      throw UsageError("--" + option + ": expected component names separated by commas, got '" + text + "'");
    out.push_back(name);
  }
  if (out.empty() || out.size() > msg::MAX_SWITCH_NAMES)
    throw UsageError("--" + option + ": expected 1 to " + std::to_string(msg::MAX_SWITCH_NAMES) + " names");
  return out;
}

// The DDS side of the client: one participant, a request writer and a reply reader with the
// service's QoS (reliable, volatile, keep last 32).
template <class Request, class RequestType, class Reply, class ReplyType>
class ServiceClient {
 public:
  ServiceClient(int domain, const char* request_topic, const char* reply_topic) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos = factory->get_default_participant_qos();
    pqos.name("singularis/switch-client");
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain), pqos);
    if (participant_ == nullptr) throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain));
    fdds::TypeSupport req_type(new RequestType());
    fdds::TypeSupport rep_type(new ReplyType());
    if (req_type.register_type(participant_) != ReturnCode_t::RETCODE_OK ||
        rep_type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("cannot register the switch types");
    fdds::Topic* req = participant_->create_topic(request_topic, req_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* rep = participant_->create_topic(reply_topic, rep_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Publisher* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::Subscriber* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (req == nullptr || rep == nullptr || pub == nullptr || sub == nullptr)
      throw std::runtime_error("cannot create the switch topics");
    fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 32;
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20000000u);
    fdds::DataReaderQos rq = sub->get_default_datareader_qos();
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 32;
    writer_ = pub->create_datawriter(req, wq);
    reader_ = sub->create_datareader(rep, rq);
    if (writer_ == nullptr || reader_ == nullptr) throw std::runtime_error("cannot create the switch writer or reader");
  }
  ~ServiceClient() {
    if (participant_ != nullptr) {
      participant_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }
  ServiceClient(const ServiceClient&) = delete;
  ServiceClient& operator=(const ServiceClient&) = delete;

  // Waits until the request writer and the reply reader have matched a deployment's switch
  // service, then until no further process joins for 0.3 s (a deployment of several processes
  // has a service in each). False if nothing matched within `timeout` s.
  bool waitForService(double timeout) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
    int last = -1;
    auto stable_since = Clock::now();
    while (Clock::now() < deadline) {
      fdds::PublicationMatchedStatus pw;
      fdds::SubscriptionMatchedStatus sr;
      writer_->get_publication_matched_status(pw);
      reader_->get_subscription_matched_status(sr);
      const int n = pw.current_count > 0 && sr.current_count > 0 ? pw.current_count : 0;
      if (n != last) {
        last = n;
        stable_since = Clock::now();
      } else if (n > 0 && Clock::now() - stable_since > std::chrono::milliseconds(300)) {
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return last > 0;
  }

  bool send(const Request& r) { return writer_->write(const_cast<Request*>(&r)) == true; }

  // The reply to (id, client), or nothing within `timeout` s.
  std::optional<Reply> reply(std::uint64_t id, const std::string& client, double timeout) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
    Reply r;
    fdds::SampleInfo info;
    while (Clock::now() < deadline) {
      while (reader_->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK)
        if (info.valid_data && r.request_id() == id && r.client().to_string() == client) return r;
      reader_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000u));
    }
    return std::nullopt;
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

using SwitchClient =
    ServiceClient<msg::SwitchRequest, msg::SwitchRequestPubSubType, msg::SwitchReply, msg::SwitchReplyPubSubType>;
using LoadClient =
    ServiceClient<msg::LoadRequest, msg::LoadRequestPubSubType, msg::LoadReply, msg::LoadReplyPubSubType>;

// Sends the request until its reply comes (the topics are volatile: a request or a reply can miss a
// process whose discovery of this client is not complete yet; the deployment answers an id once
// and repeats its reply).
template <class Client, class Request>
auto askUntilAnswered(Client& dds, const Request& request, std::uint64_t id, const std::string& client, double timeout)
    -> decltype(dds.reply(id, client, timeout)) {
  decltype(dds.reply(id, client, timeout)) reply;
  if (!dds.send(request)) return reply;
  const auto give_up = Clock::now() + std::chrono::duration<double>(timeout + 5.0);
  while (!reply && Clock::now() < give_up) {
    reply = dds.reply(id, client, std::min(timeout + 0.5, 1.0));
    if (!reply && !dds.send(request)) break;
  }
  return reply;
}

int parseDomainOption(const Args& args) {
  if (!args.has("domain")) return 0;
  const double d = parseNumber(args.get("domain"), "domain");
  if (d < 0 || d > 232 || d != static_cast<int>(d)) throw UsageError("--domain: expected an integer in [0, 232]");
  return static_cast<int>(d);
}

double parseTimeoutOption(const Args& args, double fallback) {
  if (!args.has("timeout")) return fallback;
  const double timeout = parseNumber(args.get("timeout"), "timeout");
  if (!(timeout > 0.0) || timeout > 3600.0) throw UsageError("--timeout: expected seconds in (0, 3600]");
  return timeout;
}

// singularis switch --load FILE.xml --process NAME [--library LIB] [--timeout S] [--domain N] [--deployment NAME]
int runLoad(const Args& args) {
  for (const char* o : {"activate", "deactivate", "strict", "best-effort"})
    if (args.has(o)) throw UsageError(std::string("--load cannot be combined with --") + o + " (load, then switch)");
  if (!args.has("process")) throw UsageError("--load needs --process NAME (the process to load the component into)");
  const std::string file = args.get("load");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UsageError("--load: cannot read '" + file + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string fragment = ss.str();
  // An XML declaration of the fragment's file is not part of the fragment.
  // (Its line is kept, so that the reasons' fragment line numbers are the file's.)
  if (fragment.compare(0, 5, "<?xml") == 0 && fragment.find("?>") != std::string::npos)
    fragment.erase(0, fragment.find("?>") + 2);
  if (fragment.find("<component") == std::string::npos)
    throw UsageError("--load: '" + file + "' holds no <component> element");
  if (fragment.size() > msg::MAX_FRAGMENT_LENGTH)
    throw UsageError("--load: the fragment has " + std::to_string(fragment.size()) + " characters, at most " +
                     std::to_string(msg::MAX_FRAGMENT_LENGTH));
  msg::LoadRequest request;
  request.fragment(fragment.c_str());
  if (args.get("process").size() > msg::NAME_LENGTH) throw UsageError("--process: name too long");
  request.process(args.get("process").c_str());
  if (args.has("library")) {
    // A library that exists here is named by its absolute path (the deployment resolves the rest).
    std::string lib = args.get("library");
    char buf[PATH_MAX];
    if (lib.find('/') != std::string::npos && ::realpath(lib.c_str(), buf) != nullptr) lib = buf;
    if (lib.size() > msg::MAX_LIBRARY_LENGTH) throw UsageError("--library: path too long");
    request.library(lib.c_str());
  }
  const double timeout = parseTimeoutOption(args, 5.0);
  request.timeout(timeout);
  const int domain = parseDomainOption(args);
  if (args.has("deployment")) {
    if (args.get("deployment").size() > msg::NAME_LENGTH) throw UsageError("--deployment: name too long");
    request.deployment(args.get("deployment").c_str());
  }
  const std::string client = "singularis-switch-" + std::to_string(getpid());
  const std::uint64_t id = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  request.client(client.c_str());
  request.request_id(id);
  LoadClient dds(domain, framework::kLoadRequestTopic, framework::kLoadReplyTopic);
  if (!dds.waitForService(10.0)) {
    std::cerr << "singularis switch: no deployment with a switch group answers on domain " << domain
              << " (is it running? on this domain?)\n";
    return 1;
  }
  const auto reply = askUntilAnswered(dds, request, id, client, timeout);
  if (!reply) {
    std::cerr << "singularis switch: no reply within " << timeout + 5.0 << " s\n";
    return 1;
  }
  const std::string where = " (deployment '" + reply->deployment().to_string() + "', process '" +
                            reply->process().to_string() + "')";
  if (!reply->done()) {
    std::cerr << "singularis switch: load refused" << where << ": " << reply->reason().to_string() << "\n";
    return 1;
  }
  std::cout << "loaded '" << reply->component_name().to_string() << "'" << where
            << ", inactive: singularis switch --activate " << reply->component_name().to_string()
            << " switches to it\n";
  return 0;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

int runSwitchCommand(int argc, char** argv) {
  const Args args(argc, argv, 2,
                  {"activate", "deactivate", "timeout", "domain", "deployment", "load", "process", "library"},
                  {"strict", "best-effort"});
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional().front() +
                     "': singularis switch --activate NAME [--deactivate NAME] [--strict|--best-effort] "
                     "[--timeout S] [--domain N] [--deployment NAME], or --load FILE.xml --process NAME "
                     "[--library LIB] [--timeout S] [--domain N]");
  if (args.has("load")) return runLoad(args);
  if (args.has("process") || args.has("library")) throw UsageError("--process and --library go with --load FILE.xml");
  if (!args.has("activate"))
    throw UsageError("--activate NAME is required (the controller to switch to; its switch group's active "
                     "member is deactivated at the same cycle)");
  if (args.has("strict") && args.has("best-effort")) throw UsageError("give --strict or --best-effort, not both");
  msg::SwitchRequest request;
  for (const std::string& n : splitNames(args.get("activate"), "activate")) request.activate().push_back(n);
  if (args.has("deactivate"))
    for (const std::string& n : splitNames(args.get("deactivate"), "deactivate")) request.deactivate().push_back(n);
  request.strictness(args.has("best-effort") ? msg::SWITCH_BEST_EFFORT : msg::SWITCH_STRICT);
  const double timeout = parseTimeoutOption(args, 2.0);
  request.timeout(timeout);
  const int domain = parseDomainOption(args);
  if (args.has("deployment")) {
    if (args.get("deployment").size() > msg::NAME_LENGTH) throw UsageError("--deployment: name too long");
    request.deployment(args.get("deployment").c_str());
  }
  const std::string client = "singularis-switch-" + std::to_string(getpid());
  const std::uint64_t id = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  request.client(client.c_str());
  request.request_id(id);

  SwitchClient dds(domain, framework::kSwitchRequestTopic, framework::kSwitchReplyTopic);
  if (!dds.waitForService(10.0)) {
    std::cerr << "singularis switch: no deployment with a switch group answers on domain " << domain
              << " (is it running? on this domain?)\n";
    return 1;
  }
  const std::optional<msg::SwitchReply> reply = askUntilAnswered(dds, request, id, client, timeout);
  if (!reply) {
    std::cerr << "singularis switch: no reply within " << timeout + 5.0 << " s\n";
    return 1;
  }
  std::vector<std::string> activated, deactivated;
  for (const auto& n : reply->activated()) activated.push_back(n.to_string());
  for (const auto& n : reply->deactivated()) deactivated.push_back(n.to_string());
  const std::string where = " (deployment '" + reply->deployment().to_string() + "', process '" +
                            reply->process().to_string() + "')";
  if (!activated.empty()) {
    std::ostringstream o;
    o.precision(3);
    o << std::fixed << "switched" << where << ": activated " << joined(activated);
    if (!deactivated.empty()) o << ", deactivated " << joined(deactivated);
    o << "; first command of cycle " << reply->effective_cycle() << " (requested at cycle "
      << reply->requested_cycle() << ", " << reply->effective_cycle() - reply->requested_cycle() << " cycles, "
      << reply->latency() * 1e3 << " ms after the request arrived)\n";
    std::cout << o.str();
  }
  if (!reply->done()) {
    std::cerr << "singularis switch: refused" << (activated.empty() ? where : std::string()) << ": "
              << reply->reason().to_string() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace singularis::cli
