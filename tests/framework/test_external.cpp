// Programs outside the deployment declared per topic (<external>, components/framework/README.md
// "Foreign participants"), over real DDS: a plain Fast DDS participant named "rig" closes the
// lockstep loop of good/external.xml (it reads `state`, writes `cmd`), and the plant applies its
// commands, one per cycle, refusing none; the same rig offering BEST_EFFORT where the plant's
// reader requests RELIABLE is named in the warning and in the failed start (its participant's
// name and GUID prefix, what it offers, what the reader requests, whom each endpoint waits for).
// After the start, a second, incompatible writer is named by the thread calling Runtime::wait,
// and the stall report of a loop whose outside writer left names the unmatched port.
// DDS domains 138, 139, 148, 149, 167.
#include "singularis/framework/participant.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/msg/JointStatePubSubTypes.h"
#include "singularis/msg/JointTorqueCommandPubSubTypes.h"
#include "runtime_test_support.hpp"
#include "test_components.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <sstream>
#include <string>
#include <thread>

namespace {

using namespace singularis::framework;
namespace fdds = eprosima::fastdds::dds;
namespace msg = singularis::msg;
using fwtest::onDomain;
using fwtest::validated;
using fwtest::waitFor;

// The outside program: participant "rig", a reader of `state` (profile lockstep) and a writer of
// `cmd` (the given writer profile).
class Rig {
 public:
  Rig(int domain, const std::string& cmd_profile) {
    EXPECT_TRUE(loadProfileFile(FWTEST_PROFILES));
    factory_ = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos q = factory_->get_default_participant_qos();
    q.name("rig");
    part_ = factory_->create_participant(domain, q);
    EXPECT_NE(part_, nullptr);
    fdds::TypeSupport cmd(new msg::JointTorqueCommandPubSubType());
    fdds::TypeSupport state(new msg::JointStatePubSubType());
    EXPECT_EQ(cmd.register_type(part_), ReturnCode_t::RETCODE_OK);
    EXPECT_EQ(state.register_type(part_), ReturnCode_t::RETCODE_OK);
    fdds::Topic* ct = part_->create_topic("cmd", cmd.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* st = part_->create_topic("state", state.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    pub_ = part_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    writer = pub_->create_datawriter_with_profile(ct, cmd_profile);
    reader = part_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader_with_profile(st, "lockstep");
    EXPECT_NE(writer, nullptr);
    EXPECT_NE(reader, nullptr);
  }
  ~Rig() {
    part_->delete_contained_entities();
    factory_->delete_participant(part_);
  }
  std::string prefix() const {
    std::ostringstream o;
    o << part_->guid().guidPrefix;
    return o.str();
  }

  // Another writer of `cmd` with a writer profile.
  fdds::DataWriter* secondWriter(const std::string& profile) {
    fdds::Topic* t = dynamic_cast<fdds::Topic*>(part_->lookup_topicdescription("cmd"));
    return t == nullptr ? nullptr : pub_->create_datawriter_with_profile(t, profile);
  }

  // Whether the rig's writer and reader have matched the plant's endpoints from the rig's side: a
  // VOLATILE command written before its writer matched the plant's reader would never arrive.
  bool matched() const {
    fdds::PublicationMatchedStatus w;
    fdds::SubscriptionMatchedStatus r;
    writer->get_publication_matched_status(w);
    reader->get_subscription_matched_status(r);
    return w.current_count >= 1 && r.current_count >= 1;
  }

  void dropWriter() {
    EXPECT_EQ(pub_->delete_datawriter(writer), ReturnCode_t::RETCODE_OK);
    writer = nullptr;
  }

  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;

 private:
  fdds::DomainParticipantFactory* factory_ = nullptr;
  fdds::DomainParticipant* part_ = nullptr;
  fdds::Publisher* pub_ = nullptr;
};

// The rig's law: tau0 = 20 (0.5 - q0), tau1 = -q1; the plant steps q += 0.001 tau.
std::vector<double> expectedTau0(int cycles) {
  std::vector<double> tau;
  double q0 = 0.0;
  for (int k = 0; k < cycles; ++k) {
    tau.push_back(20.0 * (0.5 - q0));
    q0 += 0.001 * tau.back();
  }
  return tau;
}

constexpr int kCycles = 300;

TEST(RuntimeExternal, TheDeclarationsAreReadPerTopic) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/external.xml", reg);
  const Deployment& d = v.deployment;
  ASSERT_EQ(d.externals.size(), 2u);
  EXPECT_EQ(d.externals[0].topic, "cmd");
  EXPECT_EQ(d.externals[0].role, PortDirection::kOutput);
  EXPECT_EQ(d.externals[0].count, 1);
  EXPECT_EQ(d.externals[0].qos, "lockstep_command");
  EXPECT_EQ(d.externals[0].name, "rig");
  EXPECT_EQ(d.externals[0].where.line, 10);
  EXPECT_EQ(d.externals[1].role, PortDirection::kInput);
  EXPECT_EQ(d.externalCount("cmd", PortDirection::kOutput), 1);
  EXPECT_EQ(d.externalCount("cmd", PortDirection::kInput), 0);
  EXPECT_EQ(d.externalCount("state", PortDirection::kInput), 1);
  // The profile's policies, as deploy/profiles/singularis-qos.xml states them for lockstep_command.
  EXPECT_EQ(d.externals[0].describe(),
            "1 external writer 'rig' (" + d.externals[0].where.str() +
                ", QoS of profile 'lockstep_command': RELIABLE, VOLATILE, deadline infinite, AUTOMATIC liveliness "
                "(lease 1 s), SHARED ownership, partitions (default))");
}

TEST(RuntimeExternal, AnOutsideControllerClosesTheLockstepLoop) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/external.xml", reg);
  ASSERT_TRUE(v.ok());
  Rig rig(138, "lockstep_command");
  // The rig answers each state of cycle k with the command of cycle k, until the plant finishes.
  std::atomic<bool> quit{false};
  std::atomic<int> answered{0};
  std::thread loop([&] {
    while (!quit.load() && !rig.matched()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    msg::JointState s;
    fdds::SampleInfo info;
    msg::JointTorqueCommand c;
    c.dof(2);
    c.source("rig");
    while (!quit.load()) {
      if (rig.reader->take_next_sample(&s, &info) != ReturnCode_t::RETCODE_OK) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      if (!info.valid_data) continue;
      c.stamp().cycle(s.stamp().cycle());
      c.stamp().time(s.stamp().time());
      c.tau()[0] = 20.0 * (0.5 - s.q()[0]);
      c.tau()[1] = -s.q()[1];
      EXPECT_EQ(rig.writer->write(&c, fdds::HANDLE_NIL), ReturnCode_t::RETCODE_OK);
      answered.fetch_add(1);
    }
  });
  std::ostringstream log;
  RuntimeOptions o = onDomain(138);
  o.log = &log;
  Runtime rt(v.deployment, "main", reg, o);
  rt.start();  // waits for the rig's reader and writer
  const bool finished = waitFor([&] { return rt.state("plant") == LifecycleState::kFinished; }, 60.0);
  quit.store(true);
  loop.join();
  ASSERT_TRUE(finished) << "answered " << answered.load() << "; " << log.str();
  rt.stop();
  auto* plant = dynamic_cast<fwtest::Plant*>(rt.find("plant"));
  ASSERT_NE(plant, nullptr);
  const std::vector<double> expected = expectedTau0(kCycles);
  ASSERT_EQ(plant->tau0.size(), static_cast<std::size_t>(kCycles));
  for (std::size_t k = 0; k < expected.size(); ++k) {
    ASSERT_EQ(plant->commands_per_cycle[k], 1) << k;
    ASSERT_DOUBLE_EQ(plant->tau0[k], expected[k]) << k;
    ASSERT_EQ(plant->sources[k], "rig") << k;
  }
  for (const ComponentReport& r : rt.report()) EXPECT_EQ(r.foreign_samples, 0u) << r.name;
  EXPECT_EQ(log.str().find("incompatible"), std::string::npos) << log.str();
}

TEST(RuntimeExternal, AnIncompatibleOutsiderIsNamedWhenTheStartTimesOut) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/external.xml", reg);
  ASSERT_TRUE(v.ok());
  Rig rig(139, "rt_command");  // BEST_EFFORT; the plant's reader requests RELIABLE
  std::ostringstream log;
  RuntimeOptions o = onDomain(139);
  o.log = &log;
  o.match_timeout = 8.0;  // the rig is discovered within about a second, even on a loaded machine
  Runtime rt(v.deployment, "main", reg, o);
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    rt.start();
  } catch (const RuntimeError& e) {
    error = e.what();
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(error.empty()) << "the start did not fail";
  EXPECT_LT(took, 60.0);  // bounded by the match timeout (generous: a loaded machine)
  const std::string remote = "writer of participant 'rig' (guid " + rig.prefix() + ") offers BEST_EFFORT";
  // The failure: the unmatched reader, whom it waits for, what DDS saw and who offered what.
  EXPECT_NE(error.find("process 'main': not every writer and reader matched within 8"), std::string::npos) << error;
  EXPECT_NE(error.find("component 'plant' port 'cmd': 0 of 1 writers of topic 'cmd' matched (it waits for 1 "
                       "external writer 'rig' ("),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("external.xml:10:3, QoS of profile 'lockstep_command': RELIABLE, VOLATILE"), std::string::npos)
      << error;
  EXPECT_NE(error.find("DDS found an incompatible RELIABILITY QoS"), std::string::npos) << error;
  EXPECT_NE(error.find(remote), std::string::npos) << error;
  EXPECT_NE(error.find("this reader requests RELIABLE"), std::string::npos) << error;
  EXPECT_NE(error.find("reliability: the reader requests RELIABLE but the writer offers BEST_EFFORT"),
            std::string::npos)
      << error;
  // The state writer matched the rig's reader: not listed.
  EXPECT_EQ(error.find("port 'state'"), std::string::npos) << error;
  // Printed while waiting, by the waiting thread (before the failure).
  const std::string l = log.str();
  const std::string warning = "singularis: warning: process 'main' component 'plant' port 'cmd': topic 'cmd': DDS "
                              "found an incompatible RELIABILITY QoS (";
  const auto at = l.find(warning);
  ASSERT_NE(at, std::string::npos) << l;
  EXPECT_NE(l.find(remote, at), std::string::npos) << l;
}

TEST(RuntimeExternal, AnIncompatibleWriterAfterTheStartIsLoggedByWait) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/external.xml", reg);
  ASSERT_TRUE(v.ok());
  Rig rig(148, "lockstep_command");
  std::ostringstream log;
  RuntimeOptions o = onDomain(148);
  o.log = &log;
  Runtime rt(v.deployment, "main", reg, o);
  rt.start();  // the rig's endpoints match; it answers no state, so the plant waits at cycle 0
  EXPECT_EQ(log.str().find("incompatible"), std::string::npos) << log.str();
  fdds::DataWriter* late = rig.secondWriter("rt_command");  // BEST_EFFORT
  ASSERT_NE(late, nullptr);
  const std::string warning = "singularis: warning: process 'main' component 'plant' port 'cmd': topic 'cmd': DDS "
                              "found an incompatible RELIABILITY QoS (";
  const bool logged = waitFor(
      [&] {
        rt.wait(0.0);  // the thread calling wait() prints, never a component thread
        return log.str().find(warning) != std::string::npos;
      },
      30.0);
  rt.stop();
  EXPECT_TRUE(logged) << log.str();
  EXPECT_NE(log.str().find("writer of participant 'rig' (guid " + rig.prefix() + ") offers BEST_EFFORT"),
            std::string::npos)
      << log.str();
}

TEST(RuntimeExternal, TheStallReportNamesTheOutsiderThatLeft) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/external.xml", reg);
  ASSERT_TRUE(v.ok());
  Rig rig(149, "lockstep_command");
  std::ostringstream log;
  RuntimeOptions o = onDomain(149);
  o.log = &log;
  o.stall_timeout = 2.0;
  Runtime rt(v.deployment, "main", reg, o);
  rt.start();
  ASSERT_TRUE(waitFor([&] { return rig.matched(); }, 30.0));
  // The rig answers the states of cycles 0..9, then leaves.
  msg::JointState st;
  fdds::SampleInfo info;
  msg::JointTorqueCommand c;
  c.dof(2);
  c.source("rig");
  int answered = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        while (answered < 10 && rig.reader->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          c.stamp().cycle(st.stamp().cycle());
          EXPECT_EQ(rig.writer->write(&c, fdds::HANDLE_NIL), ReturnCode_t::RETCODE_OK);
          ++answered;
        }
        return answered == 10;
      },
      60.0));
  EXPECT_EQ(rig.writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)), ReturnCode_t::RETCODE_OK);
  rig.dropWriter();
  ASSERT_EQ(rt.wait(120.0), Runtime::WaitResult::kError) << rt.waitReason();
  const std::string why = rt.waitReason();
  rt.stop();
  EXPECT_NE(why.find("process 'main' is stalled: no component ran a cycle for 2"), std::string::npos) << why;
  EXPECT_NE(why.find("unmatched: process 'main' component 'plant': port 'cmd': 0 of 1 writers of topic 'cmd' matched "
                     "(it waits for 1 external writer 'rig' ("),
            std::string::npos)
      << why;
}

// A lockstep loop whose cycle 0 never completes is reported within the start bound (twice the
// deployment's match_timeout plus its stop_timeout after the start, whatever the stall timeout;
// the barrier's start bound), naming the input that
// has no sample, how many writers matched and every writer of its topic seen, with its QoS and
// data representation: the outsider that matched and stays silent, and the one that left right
// after matching (DDS domain 167; interop.cyclone has a Cyclone DDS writer offering only XCDR2).
TEST(RuntimeExternal, ACycleZeroThatNeverCompletesIsNamedWithinTheStartBound) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/external.xml", reg);
  ASSERT_TRUE(v.ok());
  v.deployment.stop_timeout = 1.0;  // the start bound: 2 x 3 s + 1 s
  for (const bool leaves : {false, true}) {
    SCOPED_TRACE(leaves ? "the rig leaves right after matching" : "the rig stays silent");
    Rig rig(167, "lockstep_command");
    RuntimeOptions o = onDomain(167);
    std::ostringstream log;
    o.log = &log;
    o.match_timeout = 3.0;
    Runtime rt(v.deployment, "main", reg, o);
    rt.start();  // matched: the rig's reader and writer exist
    ASSERT_TRUE(waitFor([&] { return rig.matched(); }, 30.0));
    if (leaves) rig.dropWriter();
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(rt.wait(120.0), Runtime::WaitResult::kError) << rt.waitReason();
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string why = rt.waitReason();
    rt.stop();
    EXPECT_LT(took, 25.0) << why;  // 7 s after the start; never the 30 s stall timeout
    EXPECT_NE(why.find("process 'main' did not complete cycle 0 within 7 s of its start (twice the deployment's "
                       "match_timeout plus its stop_timeout); process 'main' component 'plant' waits for cycle 0: "
                       "input 'cmd' (topic 'cmd') has no sample yet; "),
              std::string::npos)
        << why;
    if (leaves) {
      EXPECT_NE(why.find("0 of 1 writers matched (it waits for 1 external writer 'rig' ("), std::string::npos) << why;
    } else {
      EXPECT_NE(why.find("1 of 1 writers matched"), std::string::npos) << why;
      EXPECT_NE(why.find("writer seen: participant 'rig' (guid " + rig.prefix() +
                         ") offers RELIABLE, VOLATILE, deadline infinite, AUTOMATIC liveliness (lease 1 s), SHARED "
                         "ownership, partitions (default), data representation XCDR1"),
                std::string::npos)
          << why;
    }
  }
}

}  // namespace
