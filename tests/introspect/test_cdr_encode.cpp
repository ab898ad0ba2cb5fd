// The omgidl encoder, size bound and parse limits of singularis::cdr, against independent sources:
//  * the size bound computed from a type's IDL text equals the generated type support's
//    m_typeSize (fastddsgen's own computation) for every framework and robot type;
//  * a value encoded from the IDL text is deserialized by the fastddsgen-generated type support
//    (as a Fast DDS reader would) into exactly the values given;
//  * values that do not fit are refused with the member's path; hostile schema texts (deep
//    nesting, huge arrays, overflowing constants, too many tokens, empty structs) end in a
//    SchemaError quickly, never in a crash or an endless loop.
#include "singularis/cdr/omgidl.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/topic_type.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include "singularis/msg/JointTorqueCommandPubSubTypes.h"
#include "singularis/msg/ProcessStatePubSubTypes.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <cmath>
#include <limits>

namespace {

using singularis::cdr::EncodeError;
using singularis::cdr::Schema;
using singularis::cdr::SchemaError;
using singularis::framework::TopicTraits;
namespace msg = singularis::msg;
using Json = nlohmann::json;

template <class T, class Support>
T deserialize(const std::vector<std::uint8_t>& bytes) {
  Support support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  T out;
  EXPECT_TRUE(support.deserialize(&payload, &out));
  return out;
}

TEST(CdrBound, EqualsTheGeneratedTypeSupportsForEveryShippedType) {
  singularis::framework::ComponentRegistry registry;
  singularis::robot_msgs::addTopicTypes(registry);
  ASSERT_GE(registry.topicTypes().size(), 13u);
  for (const singularis::framework::TopicType* t : registry.topicTypes()) {
    const Schema schema(t->idl);
    const std::optional<std::uint64_t> bound = schema.maxSerializedSize(t->dds_name);
    ASSERT_TRUE(bound.has_value()) << t->dds_name;
    EXPECT_EQ(*bound, t->max_serialized_size) << t->dds_name << " (fastddsgen's m_typeSize)";
  }
}

TEST(CdrBound, UnboundedAndHugeBounds) {
  EXPECT_FALSE(Schema("struct A { string s; };").maxSerializedSize("A").has_value());
  EXPECT_FALSE(Schema("struct A { sequence<double> s; };").maxSerializedSize("A").has_value());
  // 4 (encapsulation) + octet + pad 3 + length 4 + 5 + NUL (14), rounded up to 4 (16)
  EXPECT_EQ(*Schema("struct A { octet o; string<5> s; };").maxSerializedSize("A"), 4u + 16);
  // A sequence bound of 4e9 elements is summed in periods, not element by element.
  const auto t0 = std::chrono::steady_clock::now();
  const auto big = Schema("struct E { octet a; double b; }; struct A { sequence<E, 4000000000> s; };").maxSerializedSize("A");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  ASSERT_TRUE(big.has_value());
  // length 4, then E at 4: octet, pad to 8, double (12 bytes), then every E at 8k: 16 bytes.
  EXPECT_EQ(*big, 4u + 4 + 12 + 16ull * (4000000000ull - 1));
}

TEST(CdrEncode, JointTorqueCommandDecodedByTheGeneratedType) {
  const auto& type = TopicTraits<msg::JointTorqueCommand>::type();
  const Schema schema(type.idl);
  const Json value = Json::parse(R"({"stamp": {"cycle": 4242, "time": 4.242}, "dof": 6,
      "tau": [1.5, -2.25, 3e-300, 1e300, 0, -0.0], "source": "topic pub", "removed_directions": 2,
      "blend": 0.125, "exit_damping": true, "held": false, "clamped": 65535,
      "error": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], "law": "paper",
      "replan": {"enabled": true, "min_duration": 0.5, "max_speed": 0.25}})");
  const std::vector<std::uint8_t> bytes = schema.encode(type.dds_name, value);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01);  // CDR_LE
  const auto c = deserialize<msg::JointTorqueCommand, msg::JointTorqueCommandPubSubType>(bytes);
  EXPECT_EQ(c.stamp().cycle(), 4242u);
  EXPECT_EQ(c.stamp().time(), 4.242);
  EXPECT_EQ(c.dof(), 6);
  const double tau[6] = {1.5, -2.25, 3e-300, 1e300, 0, -0.0};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(c.tau()[i], tau[i]) << i;
  for (int i = 6; i < 12; ++i) EXPECT_EQ(c.tau()[i], 0.0) << "padded with zeros: " << i;
  EXPECT_EQ(c.source().to_string(), "topic pub");
  EXPECT_EQ(c.removed_directions(), 2);
  EXPECT_EQ(c.blend(), 0.125);
  EXPECT_TRUE(c.exit_damping());
  EXPECT_FALSE(c.held());
  EXPECT_EQ(c.clamped(), 65535);
  EXPECT_EQ(c.error()[5], 0.6);
  EXPECT_EQ(c.law().to_string(), "paper");
  EXPECT_TRUE(c.replan().enabled());
  EXPECT_FALSE(c.replan().from_desired());  // left out: zero
  EXPECT_EQ(c.replan().min_duration(), 0.5);
  EXPECT_EQ(c.replan().max_speed(), 0.25);
  // And the decoder gives the value back.
  const Json back = schema.decode(type.dds_name, bytes.data(), bytes.size());
  EXPECT_EQ(back["tau"][1].get<double>(), -2.25);
  EXPECT_EQ(back["source"], "topic pub");
  // The encoded sample is at most the type's bound.
  EXPECT_LE(bytes.size(), type.max_serialized_size);
}

TEST(CdrEncode, OctetArraysAndEmptyValues) {
  const auto& type = TopicTraits<msg::ProcessState>::type();
  const Schema schema(type.idl);
  const auto bytes = schema.encode(type.dds_name, Json::parse(R"({"state": 2, "epoch_ns": -5,
      "participant": [1, 2, 3, 255], "process": "plant"})"));
  const auto p = deserialize<msg::ProcessState, msg::ProcessStatePubSubType>(bytes);
  EXPECT_EQ(p.state(), 2);
  EXPECT_EQ(p.epoch_ns(), -5);
  EXPECT_EQ(p.participant()[0], 1);
  EXPECT_EQ(p.participant()[3], 255);
  EXPECT_EQ(p.participant()[11], 0);
  EXPECT_EQ(p.process().to_string(), "plant");
  EXPECT_EQ(p.deployment().to_string(), "");
  // An empty value is the zero sample.
  const auto z = deserialize<msg::ProcessState, msg::ProcessStatePubSubType>(schema.encode(type.dds_name, Json::object()));
  EXPECT_EQ(z.state(), 0);
  EXPECT_EQ(z.stamp().cycle(), 0u);
}

// The error message of encoding `value` as a JointTorqueCommand.
std::string refusal(const std::string& value) {
  const auto& type = TopicTraits<msg::JointTorqueCommand>::type();
  try {
    Schema(type.idl).encode(type.dds_name, Json::parse(value));
  } catch (const EncodeError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CdrEncode, RefusesWhatDoesNotFitNamingTheMember) {
  EXPECT_EQ(refusal(R"({"dofs": 6})"),
            "JointTorqueCommand: no member 'dofs' in singularis::msg::JointTorqueCommand (its members: stamp, dof, tau, "
            "source, removed_directions, blend, exit_damping, held, clamped, error, law, replan)");
  EXPECT_EQ(refusal(R"({"dof": 70000})"), "JointTorqueCommand.dof: 70000 is out of range [0, 65535]");
  EXPECT_EQ(refusal(R"({"dof": -1})"), "JointTorqueCommand.dof: -1 is out of range [0, 65535]");
  EXPECT_EQ(refusal(R"({"dof": 1.5})"), "JointTorqueCommand.dof: expected an integer, got 1.5");
  EXPECT_EQ(refusal(R"({"tau": [1,2,3,4,5,6,7,8,9,10,11,12,13]})"), "JointTorqueCommand.tau: 13 elements, the array has 12");
  EXPECT_EQ(refusal(R"({"tau": [1, "x"]})"), "JointTorqueCommand.tau[1]: expected a number, got a string");
  EXPECT_EQ(refusal(R"({"source": ")" + std::string(64, 'a') + R"("})"),
            "JointTorqueCommand.source: 64 bytes, the string holds at most 63");
  EXPECT_EQ(refusal(R"({"held": 1})"), "JointTorqueCommand.held: expected true or false, got an integer");
  EXPECT_EQ(refusal(R"({"replan": {"max_speed": true}})"), "JointTorqueCommand.replan.max_speed: expected a number, got a boolean");
  EXPECT_EQ(refusal(R"({"stamp": 3})"), "JointTorqueCommand.stamp: expected an object, got an integer");
  // Non-finite numbers never reach a motor (JSON has none; YAML's .nan arrives as a double NaN).
  const auto& type = TopicTraits<msg::JointTorqueCommand>::type();
  Json nan = Json::object();
  nan["tau"] = Json::array({std::numeric_limits<double>::quiet_NaN()});
  EXPECT_THROW(Schema(type.idl).encode(type.dds_name, nan), EncodeError);
  nan["tau"] = Json::array({std::numeric_limits<double>::infinity()});
  EXPECT_THROW(Schema(type.idl).encode(type.dds_name, nan), EncodeError);
}

// The message of a schema the parser refuses; fails the test if it takes a second or more.
std::string schemaRefusal(const std::string& idl) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string what = "(accepted)";
  try {
    Schema s(idl);
  } catch (const SchemaError& e) {
    what = e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1)) << idl.substr(0, 80);
  return what;
}

TEST(CdrLimits, HostileSchemasAreRefusedQuickly) {
  std::string deep;
  for (int i = 0; i < 40; ++i) deep += "module m" + std::to_string(i) + " { ";
  deep += "struct A { octet a; };";
  for (int i = 0; i < 40; ++i) deep += " };";
  EXPECT_NE(schemaRefusal(deep).find("nested deeper than 32 levels"), std::string::npos);
  EXPECT_NE(schemaRefusal("struct A { double a[100000][100000]; };").find("an array of more than 16777216 elements"),
            std::string::npos);
  EXPECT_NE(schemaRefusal("const long long X = 9223372036854775807 + 1; struct A { octet a[X]; };")
                .find("does not fit in 64 bits"),
            std::string::npos);
  EXPECT_NE(schemaRefusal("const long long X = 1 << 64; struct A { octet a; };").find("does not fit in 64 bits"),
            std::string::npos);
  EXPECT_NE(schemaRefusal("const long long X = 3037000500 * 3037000500; struct A { octet a; };").find("64 bits"),
            std::string::npos);
  EXPECT_NE(schemaRefusal("struct E { }; struct A { E e[1000000]; };").find("has no members"), std::string::npos);
  std::string chain = "struct S0 { octet a; };";
  for (int i = 1; i < 40; ++i) chain += " struct S" + std::to_string(i) + " { S" + std::to_string(i - 1) + " s; };";
  EXPECT_NE(schemaRefusal(chain).find("nests structs deeper than 32 levels"), std::string::npos);
  std::string seq = "struct A { ";
  for (int i = 0; i < 40; ++i) seq += "sequence<";
  seq += "octet";
  for (int i = 0; i < 40; ++i) seq += ">";
  seq += " s; };";
  EXPECT_NE(schemaRefusal(seq).find("nested deeper"), std::string::npos);
  std::string parens = "const long X = ";
  for (int i = 0; i < 100000; ++i) parens += "(";
  EXPECT_NE(schemaRefusal(parens).find("nested deeper"), std::string::npos);
  EXPECT_NE(schemaRefusal(std::string(2u << 20, ' ')).find("bytes, more than the 1048576 accepted"), std::string::npos);
  std::string many = "struct A { octet a; };";
  while (many.size() < 900000) many += " ; ; ; ; ; ; ; ; ; ;";
  EXPECT_NE(schemaRefusal(many).find("tokens"), std::string::npos);
  // And the limits can be tightened (what a learned type gets: TYPE_IDL_LENGTH of text).
  singularis::cdr::Limits small;
  small.max_text = 10;
  EXPECT_THROW(Schema("struct A { octet a; };", small), SchemaError);
}

}  // namespace
