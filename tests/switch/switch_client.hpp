// A DDS client of a deployment's switch service (idl/ControllerSwitch.idl), as any DDS application
// would write it: a request writer and a reply reader with the service's QoS; a request is sent
// again until its reply comes (the topics are volatile; the deployment answers a request id once
// and repeats its reply). Used by the soak test and the realtime benchmark.
#pragma once

#include "singularis/framework/runtime.hpp"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace switchtest {

namespace fdds = eprosima::fastdds::dds;
namespace msg = singularis::msg;

class SwitchClient {
 public:
  explicit SwitchClient(int domain, std::string name = "soak") : name_(std::move(name)) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    part_ = f->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
    if (part_ == nullptr) throw std::runtime_error("no participant");
    fdds::TypeSupport rq(new msg::SwitchRequestPubSubType()), rp(new msg::SwitchReplyPubSubType());
    rq.register_type(part_);
    rp.register_type(part_);
    auto* req = part_->create_topic(singularis::framework::kSwitchRequestTopic, rq.get_type_name(),
                                    fdds::TOPIC_QOS_DEFAULT);
    auto* rep = part_->create_topic(singularis::framework::kSwitchReplyTopic, rp.get_type_name(),
                                    fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    wq.history().depth = 32;
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20000000u);
    fdds::DataReaderQos qq = fdds::DATAREADER_QOS_DEFAULT;
    qq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qq.history().depth = 32;
    writer_ = part_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(req, wq);
    reader_ = part_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(rep, qq);
    if (writer_ == nullptr || reader_ == nullptr) throw std::runtime_error("no writer or reader");
  }
  ~SwitchClient() {
    part_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(part_);
  }
  SwitchClient(const SwitchClient&) = delete;
  SwitchClient& operator=(const SwitchClient&) = delete;

  // Until `n` switch services matched both ways (false after `timeout` s).
  bool matched(int n, double timeout = 20.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (std::chrono::steady_clock::now() < end) {
      fdds::PublicationMatchedStatus a;
      fdds::SubscriptionMatchedStatus b;
      writer_->get_publication_matched_status(a);
      reader_->get_subscription_matched_status(b);
      if (a.current_count >= n && b.current_count >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  // Sends the request and waits for its reply (nothing after `timeout` s).
  std::optional<msg::SwitchReply> ask(const std::vector<std::string>& activate, const std::vector<std::string>& deactivate,
                                      bool strict = true, double timeout = 10.0) {
    msg::SwitchRequest r;
    r.request_id(++id_);
    r.client(name_.c_str());
    for (const auto& a : activate) r.activate().push_back(a);
    for (const auto& a : deactivate) r.deactivate().push_back(a);
    r.strictness(strict ? msg::SWITCH_STRICT : msg::SWITCH_BEST_EFFORT);
    r.timeout(2.0);
    writer_->write(&r);
    const auto start = std::chrono::steady_clock::now();
    auto resend = start + std::chrono::seconds(1);
    while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(timeout)) {
      msg::SwitchReply p;
      fdds::SampleInfo info;
      while (reader_->take_next_sample(&p, &info) == ReturnCode_t::RETCODE_OK)
        if (info.valid_data && p.request_id() == id_ && p.client().to_string() == name_) return p;
      if (std::chrono::steady_clock::now() > resend) {
        writer_->write(&r);
        resend += std::chrono::seconds(1);
      }
      reader_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 1000000u));
    }
    return std::nullopt;
  }

 private:
  std::string name_;
  std::uint64_t id_ = 0;
  fdds::DomainParticipant* part_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace switchtest
