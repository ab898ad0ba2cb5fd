// A client of a deployment's request/reply services over DDS (idl/ControllerSwitch.idl: the
// switch service on singularis/switch/request and /reply, the load service on
// singularis/switch/load and /load_reply), as any DDS application would write it. Used by
// `singularis switch`, the switch tests and the realtime switch benchmark. Not for a real-time
// thread (it creates DDS entities and blocks).
#pragma once

#include "singularis/framework/participant.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/framework/topic_type.hpp"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

namespace singularis::framework {

// The DDS participant name of every client here (singularis switch, the tests, the benchmark): the
// name a deployment declares to let it operate, <operator participant="singularis/operator"/>.
inline constexpr const char* kOperatorParticipantName = "singularis/operator";

namespace service_client_detail {
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;

// The DDS side of the client: one participant (participant.hpp), a request writer and a reply
// reader with the services' QoS (serviceWriterQos / serviceReaderQos: reliable, volatile, keep last 32).
template <class Request, class RequestType, class Reply, class ReplyType>
class ServiceClient {

 public:
  // `properties`: DDS Security for the client's participant (securityProperties()), or none;
  // `name`: the participant's name (what a deployment's <operator participant> declares).
  ServiceClient(int domain, const char* request_topic, const char* reply_topic,
                std::vector<std::pair<std::string, std::string>> properties = {},
                std::string name = kOperatorParticipantName)
      : participant_(domain, clientOptions(std::move(properties), std::move(name))) {
    fdds::Topic* req = participant_.topic(request_topic, TopicTraits<Request>::type());
    fdds::Topic* rep = participant_.topic(reply_topic, TopicTraits<Reply>::type());
    writer_ = participant_.publisher()->create_datawriter(req, serviceWriterQos(participant_));
    reader_ = participant_.subscriber()->create_datareader(rep, serviceReaderQos(participant_));
    if (writer_ == nullptr || reader_ == nullptr)
      throw std::runtime_error(std::string("cannot create the writer of ") + request_topic + " or the reader of " +
                               reply_topic + " (with DDS Security: does the identity's permissions file allow it?)");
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

  // Until at least `n` services matched both ways (false after `timeout` s).
  bool matched(int n, double timeout) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
    while (Clock::now() < deadline) {
      fdds::PublicationMatchedStatus pw;
      fdds::SubscriptionMatchedStatus sr;
      writer_->get_publication_matched_status(pw);
      reader_->get_subscription_matched_status(sr);
      if (pw.current_count >= n && sr.current_count >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  // Takes every reply received so far and calls f(reply) for each (a client that wants every
  // process's answer, not only the first).
  template <class F>
  void takeReplies(F&& f) {
    Reply r;
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&r, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) f(r);
  }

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
  static ParticipantOptions clientOptions(std::vector<std::pair<std::string, std::string>> properties,
                                          std::string name) {
    ParticipantOptions o;
    o.name = std::move(name);
    o.context = "switch client";
    o.properties = std::move(properties);
    return o;
  }

  DdsParticipant participant_;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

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

}  // namespace service_client_detail

using service_client_detail::askUntilAnswered;
using service_client_detail::ServiceClient;

using SwitchClient =
    ServiceClient<msg::SwitchRequest, msg::SwitchRequestPubSubType, msg::SwitchReply, msg::SwitchReplyPubSubType>;
using LoadClient =
    ServiceClient<msg::LoadRequest, msg::LoadRequestPubSubType, msg::LoadReply, msg::LoadReplyPubSubType>;

}  // namespace singularis::framework
