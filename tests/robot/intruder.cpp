// An attacker for test_takeover.py and test_floods.py: a plain Fast DDS program, outside any
// deployment, with none of the framework's code (only the generated types and Fast DDS).
//
//   intruder takeover DOMAIN FRAGMENT_FILE PROCESS NAME [GUID_PREFIX]
//       joins as participant NAME (with GUID_PREFIX, 12 dot-separated hex bytes, if given) and
//       tries to take the arm over as the issue did: a LoadRequest with the <component> fragment
//       of FRAGMENT_FILE into PROCESS, then a SwitchRequest activating that component, each sent
//       until its reply comes (20 s at most). Prints "load done=D reason=R" and "switch done=D
//       reason=R", then, for 2.5 s, reads the deployment's status topic (singularis/status) and
//       prints, per process, "status PROCESS refused_requests N latest TEXT" (the largest count seen
//       and the latest refusal). Exit 0 if both were refused, 1 if either was done, 3 if a reply
//       never came.
//   intruder flood DOMAIN PROFILE_FILE WRITER_PROFILE RATE_HZ NAME
//       writes JointTorqueCommand samples on topic `torque` with the profile WRITER_PROFILE of
//       PROFILE_FILE, at RATE_HZ (absolute deadlines), whether or not a reader is matched: 40 N m
//       on every joint, cycle stamps from 0, source "controller" (what the victim's controller
//       calls itself). Until SIGTERM or SIGINT; then prints "written N" and exits 0.
//
// Exit status 2 for bad arguments or a DDS failure.
#include "singularis/msg/ComponentStatusPubSubTypes.h"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"
#include "singularis/msg/JointTorqueCommandPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

namespace fdds = eprosima::fastdds::dds;
namespace msg = singularis::msg;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> quit{false};
void onSignal(int) { quit.store(true); }

fdds::DomainParticipant* join(int domain, const std::string& name, const char* prefix) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = factory->get_default_participant_qos();
  pq.name(name);
  if (prefix != nullptr) {
    std::istringstream in(prefix);
    for (int i = 0; i < 12; ++i) {
      std::string byte;
      if (!std::getline(in, byte, '.') || byte.size() != 2) return nullptr;
      pq.wire_protocol().prefix.value[i] = static_cast<eprosima::fastrtps::rtps::octet>(std::stoi(byte, nullptr, 16));
    }
  }
  return factory->create_participant(domain, pq);
}

fdds::DataWriterQos serviceWriterQos(fdds::Publisher* pub) {
  fdds::DataWriterQos q = pub->get_default_datawriter_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 32;
  q.data_sharing().off();
  return q;
}

fdds::DataReaderQos serviceReaderQos(fdds::Subscriber* sub) {
  fdds::DataReaderQos q = sub->get_default_datareader_qos();
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 32;
  q.data_sharing().off();
  return q;
}

// Sends `request` (its id and client set) until the reply with its id comes; false after 20 s.
template <class Request, class Reply>
bool ask(fdds::DataWriter* w, fdds::DataReader* r, Request& request, Reply& reply) {
  const auto give_up = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < give_up) {
    fdds::PublicationMatchedStatus pm;
    w->get_publication_matched_status(pm);
    if (pm.current_count > 0) {
      w->write(&request);
      const auto next = Clock::now() + std::chrono::seconds(1);
      fdds::SampleInfo info;
      while (Clock::now() < next) {
        while (r->take_next_sample(&reply, &info) == ReturnCode_t::RETCODE_OK)
          if (info.valid_data && reply.request_id() == request.request_id() && reply.client() == request.client())
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  return false;
}

std::string attributeOf(const std::string& fragment, const std::string& name) {
  const std::size_t at = fragment.find(" " + name + "=\"");
  if (at == std::string::npos) return "";
  const std::size_t from = at + name.size() + 3;
  return fragment.substr(from, fragment.find('"', from) - from);
}

int takeover(int domain, const std::string& fragment_file, const std::string& process, const std::string& name,
             const char* prefix) {
  std::ifstream in(fragment_file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string fragment = text.str();
  if (!in || fragment.empty()) return 2;
  fdds::DomainParticipant* part = join(domain, name, prefix);
  if (part == nullptr) return 2;
  fdds::TypeSupport lreq(new msg::LoadRequestPubSubType()), lrep(new msg::LoadReplyPubSubType()),
      sreq(new msg::SwitchRequestPubSubType()), srep(new msg::SwitchReplyPubSubType()),
      status(new msg::ComponentStatusPubSubType());
  for (fdds::TypeSupport* t : {&lreq, &lrep, &sreq, &srep, &status}) t->register_type(part);
  fdds::Publisher* pub = part->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* sub = part->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  auto topic = [&](const char* n, fdds::TypeSupport& t) { return part->create_topic(n, t.get_type_name(), fdds::TOPIC_QOS_DEFAULT); };
  fdds::DataWriter* load_w = pub->create_datawriter(topic("singularis/switch/load", lreq), serviceWriterQos(pub));
  fdds::DataReader* load_r = sub->create_datareader(topic("singularis/switch/load_reply", lrep), serviceReaderQos(sub));
  fdds::DataWriter* sw_w = pub->create_datawriter(topic("singularis/switch/request", sreq), serviceWriterQos(pub));
  fdds::DataReader* sw_r = sub->create_datareader(topic("singularis/switch/reply", srep), serviceReaderQos(sub));
  fdds::DataReaderQos sq = sub->get_default_datareader_qos();
  sq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  sq.history().depth = 64;
  fdds::DataReader* st_r = sub->create_datareader(topic("singularis/status", status), sq);
  if (load_w == nullptr || load_r == nullptr || sw_w == nullptr || sw_r == nullptr || st_r == nullptr) return 2;

  const std::string client = "intruder-" + std::to_string(::getpid());
  int result = 0;
  msg::LoadRequest l;
  l.request_id(1);
  l.client(client);
  l.process(process);
  l.fragment(fragment);
  l.timeout(5.0);
  msg::LoadReply lr;
  if (!ask(load_w, load_r, l, lr)) {
    std::printf("load no reply\n");
    result = 3;
  } else {
    std::printf("load done=%d reason=%s\n", lr.done() ? 1 : 0, lr.reason().c_str());
    if (lr.done()) result = 1;
  }
  msg::SwitchRequest s;
  s.request_id(2);
  s.client(client);
  s.activate().push_back(attributeOf(fragment, "name"));
  s.strictness(msg::SWITCH_STRICT);
  s.timeout(2.0);
  msg::SwitchReply sr;
  if (!ask(sw_w, sw_r, s, sr)) {
    std::printf("switch no reply\n");
    result = 3;
  } else {
    std::printf("switch done=%d reason=%s\n", sr.done() ? 1 : 0, sr.reason().c_str());
    if (sr.done() && result == 0) result = 1;
  }
  // What the deployment says on its status topic (its period is 1 s), per process: each process
  // counts the requests it would have answered.
  std::map<std::string, std::pair<unsigned long long, std::string>> seen;
  const auto until = Clock::now() + std::chrono::milliseconds(2500);
  msg::ComponentStatus cs;
  fdds::SampleInfo info;
  while (Clock::now() < until) {
    while (st_r->take_next_sample(&cs, &info) == ReturnCode_t::RETCODE_OK) {
      auto& s = seen[cs.process().to_string()];
      if (info.valid_data && cs.refused_requests() >= s.first) s = {cs.refused_requests(), cs.refused_request().to_string()};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (const auto& [process, s] : seen)
    std::printf("status %s refused_requests %llu latest %s\n", process.c_str(), s.first, s.second.c_str());
  std::fflush(stdout);
  part->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(part);
  return result;
}

int flood(int domain, const char* profiles, const char* profile, double rate, const std::string& name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(profiles) != ReturnCode_t::RETCODE_OK) return 2;
  fdds::DomainParticipant* part = join(domain, name, nullptr);
  if (part == nullptr) return 2;
  fdds::TypeSupport t(new msg::JointTorqueCommandPubSubType());
  t.register_type(part);
  fdds::Topic* torque = part->create_topic("torque", t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::DataWriter* w = part->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter_with_profile(torque, profile);
  if (w == nullptr) return 2;
  msg::JointTorqueCommand c;
  c.dof(6);
  for (std::size_t i = 0; i < 6; ++i) c.tau()[i] = 40.0;
  c.source("controller");
  std::printf("ready\n");
  std::fflush(stdout);
  const long period = static_cast<long>(1e9 / rate);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  unsigned long long written = 0;
  while (!quit.load()) {
    c.stamp().cycle(written);
    c.stamp().time(1e-3 * static_cast<double>(written));
    if (w->write(&c, fdds::HANDLE_NIL) == ReturnCode_t::RETCODE_OK) ++written;
    next.tv_nsec += period;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  std::printf("written %llu\n", written);
  part->delete_contained_entities();
  factory->delete_participant(part);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, onSignal);
  std::signal(SIGINT, onSignal);
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "takeover" && (argc == 6 || argc == 7))
    return takeover(std::atoi(argv[2]), argv[3], argv[4], argv[5], argc == 7 ? argv[6] : nullptr);
  if (mode == "flood" && argc == 7) {
    const double rate = std::atof(argv[5]);
    if (!(rate >= 1.0 && rate <= 1e6)) return 2;
    return flood(std::atoi(argv[2]), argv[3], argv[4], rate, argv[6]);
  }
  std::fprintf(stderr,
               "usage: intruder takeover DOMAIN FRAGMENT_FILE PROCESS NAME [GUID_PREFIX]\n"
               "       intruder flood DOMAIN PROFILE_FILE WRITER_PROFILE RATE_HZ NAME\n");
  return 2;
}
