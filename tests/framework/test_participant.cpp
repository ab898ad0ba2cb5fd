// framework::DdsParticipant, the one participant set-up of the runtime, the service clients, the
// recorder, the replayer and the benchmarks: checked creation with one message, the shipped
// participant profile applied (figures from deploy/profiles/singularis-qos.xml), topics created
// once, the services' QoS matching, and deletion of everything it contains.
#include "singularis/framework/participant.hpp"
#include "singularis/framework/topic_type.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace singularis::framework;

constexpr int kDomain = 113;

TEST(Participant, UnknownProfileIsOneMessageNamingIt) {
  ParticipantOptions o;
  o.profile = "no_such_participant_profile";
  o.context = "deploy.xml:3:5: process 'control'";
  try {
    DdsParticipant p(kDomain, o);
    FAIL() << "created a participant with an unknown profile";
  } catch (const DdsSetupError& e) {
    EXPECT_STREQ(e.what(), "deploy.xml:3:5: process 'control': participant profile 'no_such_participant_profile' not found");
  }
  EXPECT_EQ(fdds::DomainParticipantFactory::get_instance()->lookup_participant(kDomain), nullptr);
}

// The shipped profile (5 announcements 20 ms apart, a 10 s lease: singularis-qos.xml) and the
// tools' quick discovery without a profile give the participant the same discovery figures.
TEST(Participant, ShippedProfileAndQuickDiscoveryAgree) {
  ASSERT_TRUE(loadProfileFile(FWTEST_PROFILES));
  ASSERT_TRUE(loadProfileFile(FWTEST_PROFILES));  // again, as every runtime of a process does
  ParticipantOptions shipped;
  shipped.profile = "singularis_participant";
  shipped.name = "test/shipped";
  ParticipantOptions quick;
  quick.quick_discovery = true;
  quick.name = "test/quick";
  DdsParticipant a(kDomain, shipped), b(kDomain, quick);
  for (const DdsParticipant* p : {&a, &b}) {
    const auto& disc = p->get()->get_qos().wire_protocol().builtin.discovery_config;
    EXPECT_EQ(disc.initial_announcements.count, 5u);
    EXPECT_EQ(disc.initial_announcements.period, eprosima::fastrtps::Duration_t(0, 20000000u));
    EXPECT_EQ(disc.leaseDuration, eprosima::fastrtps::Duration_t(10, 0));
  }
  EXPECT_EQ(a.get()->get_qos().name().to_string(), "test/shipped");
}

// A topic is created once; a writer and a reader with the services' QoS on it match, reliable and
// volatile; reset() deletes the participant with everything in it.
TEST(Participant, TopicsOnceServicesMatchResetDeletes) {
  DdsParticipant p(kDomain, ParticipantOptions{});
  const TopicType& type = TopicTraits<singularis::msg::SwitchRequest>::type();
  fdds::Topic* t = p.topic("test/participant", type);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(p.topic("test/participant", type), t);
  EXPECT_EQ(p.publisher(), p.publisher());
  const fdds::DataWriterQos wq = serviceWriterQos(p);
  const fdds::DataReaderQos rq = serviceReaderQos(p);
  EXPECT_EQ(wq.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(rq.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(rq.history().depth, 32);
  fdds::DataWriter* w = p.publisher()->create_datawriter(t, wq);
  fdds::DataReader* r = p.subscriber()->create_datareader(t, rq);
  ASSERT_NE(w, nullptr);
  ASSERT_NE(r, nullptr);
  fdds::PublicationMatchedStatus st;
  for (int i = 0; i < 400; ++i) {
    w->get_publication_matched_status(st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(st.current_count, 1);
  p.reset();
  EXPECT_EQ(p.get(), nullptr);
  EXPECT_EQ(fdds::DomainParticipantFactory::get_instance()->lookup_participant(kDomain), nullptr);
  p.reset();  // idempotent
}

}  // namespace
