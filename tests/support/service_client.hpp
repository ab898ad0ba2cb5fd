// A DDS client of one of a deployment's request/reply services (the switch and load services of
// idl/ControllerSwitch.idl), as any DDS application would write it: a request writer and a reply
// reader with the service's QoS (reliable, volatile, history 32). The callers decide how to wait
// and when to resend (the topics are volatile: a request sent before the service matched is
// lost; the service answers a request id once and repeats that reply to a resent request).
// Used by the framework's switch tests, the switch soak test and the realtime switch benchmark.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

namespace testsupport {

template <class Request, class RequestType, class Reply, class ReplyType>
class ServiceClient {
 public:
  ServiceClient(int domain, const std::string& request_topic, const std::string& reply_topic) {
    namespace fdds = eprosima::fastdds::dds;
    auto* f = fdds::DomainParticipantFactory::get_instance();
    part_ = f->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
    if (part_ == nullptr) throw std::runtime_error("no participant on domain " + std::to_string(domain));
    fdds::TypeSupport rq(new RequestType()), rp(new ReplyType());
    rq.register_type(part_);
    rp.register_type(part_);
    auto* req = part_->create_topic(request_topic, rq.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* rep = part_->create_topic(reply_topic, rp.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    wq.history().depth = 32;
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20000000u);
    fdds::DataReaderQos qq = fdds::DATAREADER_QOS_DEFAULT;
    qq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qq.history().depth = 32;
    if (req != nullptr && rep != nullptr) {
      writer_ = part_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(req, wq);
      reader_ = part_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(rep, qq);
    }
    if (writer_ == nullptr || reader_ == nullptr) {
      part_->delete_contained_entities();
      f->delete_participant(part_);
      throw std::runtime_error("no writer of '" + request_topic + "' or reader of '" + reply_topic + "'");
    }
  }
  ~ServiceClient() {
    part_->delete_contained_entities();
    eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->delete_participant(part_);
  }
  ServiceClient(const ServiceClient&) = delete;
  ServiceClient& operator=(const ServiceClient&) = delete;

  // Until `n` services matched both ways (false after `timeout_s`).
  bool matched(int n, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      eprosima::fastdds::dds::PublicationMatchedStatus a;
      eprosima::fastdds::dds::SubscriptionMatchedStatus b;
      writer_->get_publication_matched_status(a);
      reader_->get_subscription_matched_status(b);
      if (a.current_count >= n && b.current_count >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  void send(const Request& r) { writer_->write(const_cast<Request*>(&r)); }

  // Takes every reply received so far and calls f(reply) for each; stops early (true) when f
  // returns true.
  template <class F>
  bool takeReplies(F&& f) {
    Reply p;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&p, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data && f(p)) return true;
    return false;
  }

  // Blocks until a reply is unread or `seconds` pass.
  void waitForReply(double seconds) {
    const auto whole = static_cast<std::int32_t>(seconds);
    const auto ns = static_cast<std::uint32_t>((seconds - whole) * 1e9);
    reader_->wait_for_unread_message(eprosima::fastrtps::Duration_t(whole, ns));
  }

 private:
  eprosima::fastdds::dds::DomainParticipant* part_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace testsupport
