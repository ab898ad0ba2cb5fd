// Types on the wire: a TypeAdvertiser (what every process of a deployment runs) describes types
// on singularis/types, and a TypeCatalog on another participant learns them, also when it joins
// later (transient-local). A plain Fast DDS writer of TypeDescription plays a hostile or broken
// program: a name that is no IDL name, a text that does not parse, one that does not define the
// type, a type whose samples would be too large, a second text for a learned type, a new text for
// a type of the catalog. None of them is learned; each is one line of problems(). DDS domain 151.
#include "singularis/framework/participant.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/type_advertisement.hpp"
#include "singularis/msg/TypeDescriptionPubSubTypes.h"
#include "singularis/record/type_catalog.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <thread>

namespace {

namespace fw = singularis::framework;
namespace msg = singularis::msg;
namespace fdds = eprosima::fastdds::dds;
using singularis::record::TypeCatalog;

constexpr int kDomain = 151;

std::unique_ptr<fw::DdsParticipant> participant(const std::string& name) {
  fw::ParticipantOptions o;
  o.name = name;
  o.quick_discovery = true;
  return std::make_unique<fw::DdsParticipant>(kDomain, o);
}

std::vector<fw::TopicType> builtins() {
  std::vector<fw::TopicType> v;
  for (const fw::TopicType* t : fw::builtinTopicTypes()) v.push_back(*t);
  return v;
}

TEST(TypeCatalog, LearnsWhatAnAdvertiserDescribedBeforeItJoined) {
  auto a = participant("test/advertiser");
  fw::TypeAdvertiser advertiser(*a, "dep", "proc");
  const auto& robot = singularis::robot_msgs::topicTypes();
  EXPECT_TRUE(advertiser.advertise(robot).empty());
  EXPECT_EQ(advertiser.written(), robot.size());
  EXPECT_TRUE(advertiser.advertise(robot).empty());  // each type once
  EXPECT_EQ(advertiser.written(), robot.size());

  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // written before the catalog exists
  auto b = participant("test/catalog");
  TypeCatalog catalog(builtins());
  catalog.learnFrom(*b);
  for (const fw::TopicType* t : robot) {
    const fw::TopicType* learned = catalog.waitFor(t->dds_name, 20.0);
    ASSERT_NE(learned, nullptr) << t->dds_name;
    EXPECT_EQ(learned->idl, t->idl);
    EXPECT_EQ(learned->max_serialized_size, t->max_serialized_size) << "the bound computed from the text";
    EXPECT_EQ(learned->name, t->name);
  }
  const auto learned = catalog.learned();
  ASSERT_EQ(learned.size(), robot.size());
  EXPECT_EQ(learned.front().deployment, "dep");
  EXPECT_EQ(learned.front().process, "proc");
  EXPECT_TRUE(catalog.problems().empty());
  // A type of the catalog is found without learning; an unknown one waits, then is unknown.
  const fw::TopicType* found = nullptr;
  EXPECT_EQ(catalog.lookup("singularis::msg::ProcessState", found), TypeCatalog::Lookup::kKnown);
  EXPECT_EQ(catalog.lookup("nobody::Knows", found), TypeCatalog::Lookup::kWaiting);
  catalog.stop();
}

// Writes raw descriptions as a program outside the framework could.
class Forger {
 public:
  Forger() : dds_(participant("test/forger")) {
    fdds::Topic* topic = dds_->topic(fw::kTypeTopic, fw::TopicTraits<msg::TypeDescription>::type());
    writer_ = dds_->publisher()->create_datawriter(topic, fw::typeWriterQos(*dds_));
  }
  void write(const std::string& name, const std::string& idl) {
    auto d = std::make_unique<msg::TypeDescription>();
    d->type_name(name);
    d->idl(idl);
    d->process("forger");
    ASSERT_TRUE(writer_->write(d.get()));
  }

 private:
  std::unique_ptr<fw::DdsParticipant> dds_;
  fdds::DataWriter* writer_ = nullptr;
};

bool mentions(const std::vector<std::string>& problems, const std::string& a, const std::string& b) {
  for (const std::string& p : problems)
    if (p.find(a) != std::string::npos && p.find(b) != std::string::npos) return true;
  return false;
}

TEST(TypeCatalog, RefusesBrokenAndHostileDescriptions) {
  auto b = participant("test/catalog2");
  TypeCatalog catalog(builtins());
  catalog.learnFrom(*b);
  Forger f;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  f.write("x; rm -rf /", "struct A { octet a; };");
  f.write("bad::Parse", "module bad { struct Parse { octet a[ }; };");
  f.write("not::There", "module not { struct Elsewhere { octet a; }; };");
  f.write("big::Sample", "module big { struct Sample { octet a[16777216]; double b[4]; }; };");
  f.write("ok::First", "module ok { struct First { double a; }; };");
  f.write("singularis::msg::ProcessState", "module singularis { module msg { struct ProcessState { octet a; }; }; };");
  ASSERT_NE(catalog.waitFor("ok::First", 20.0), nullptr);
  f.write("ok::First", "module ok { struct First { octet changed; }; };");
  // Every refusal is reported; wait until the last one has arrived.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!mentions(catalog.problems(), "'ok::First'", "another IDL text") && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto p = catalog.problems();
  std::ostringstream all;
  for (const auto& s : p) all << s << "\n";
  EXPECT_TRUE(mentions(p, "'x; rm -rf /'", "is not a scoped IDL type name")) << all.str();
  EXPECT_TRUE(mentions(p, "'bad::Parse'", "does not parse: line 1")) << all.str();
  EXPECT_TRUE(mentions(p, "'not::There'", "does not define struct not::There")) << all.str();
  EXPECT_TRUE(mentions(p, "'big::Sample'", "more than the 16777216 accepted")) << all.str();
  EXPECT_TRUE(mentions(p, "'singularis::msg::ProcessState'", "the catalog's is used")) << all.str();
  EXPECT_TRUE(mentions(p, "'ok::First'", "the first is used")) << all.str();
  EXPECT_EQ(catalog.find("x; rm -rf /"), nullptr);
  EXPECT_EQ(catalog.find("bad::Parse"), nullptr);
  EXPECT_EQ(catalog.find("not::There"), nullptr);
  EXPECT_EQ(catalog.find("big::Sample"), nullptr);
  EXPECT_EQ(catalog.find("singularis::msg::ProcessState")->idl, fw::TopicTraits<msg::ProcessState>::type().idl);
  EXPECT_EQ(catalog.find("ok::First")->idl, "module ok { struct First { double a; }; };");
  EXPECT_EQ(catalog.find("ok::First")->max_serialized_size, 4u + 8u);
  EXPECT_EQ(catalog.learned().size(), 1u);
  catalog.stop();
}

TEST(TypeCatalog, CheckDescriptionWithoutDds) {
  std::string why;
  auto t = TypeCatalog::checkDescription("::m::T", "module m { struct T { string s; }; };", why);
  ASSERT_TRUE(t.has_value()) << why;
  EXPECT_EQ(t->dds_name, "m::T");
  EXPECT_EQ(t->name, "T");
  EXPECT_FALSE(t->bounded);
  EXPECT_EQ(t->max_serialized_size, singularis::record::kUnboundedSampleSize);
  EXPECT_FALSE(TypeCatalog::checkDescription("m::T", std::string(70000, ' '), why).has_value());
  EXPECT_NE(why.find("longer than 65535"), std::string::npos) << why;
}

}  // namespace
