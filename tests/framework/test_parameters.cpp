// Parameters: strict parsing, ranges, enums, required values, declaration errors.
#include "singularis/framework/component.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <gtest/gtest.h>

namespace {

using namespace singularis::framework;
namespace msg = singularis::msg;

class WithParams final : public Component {
 public:
  WithParams() {
    declareParameter(gain, "gain", 2.0, "N m per rad", Range<double>::between(-10.0, 10.0));
    declareParameter(period, "period", 0.001, "s", Range<double>::above(0.0));
    declareParameter(count, "count", 3, "things", Range<int>::atLeast(0));
    declareParameter(flag, "flag", true, "a switch");
    declareParameter(text, "text", std::string("hello"), "words");
    declareParameter(law, "law", "paper", {"osc", "dls", "paper"}, "control law");
    declareRequiredParameter(urdf, "urdf", "robot file");
    declareInput(in, "in", "state");
    declareOutput(out, "out", "command", PortOptions::commandOutput());
  }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }
  Parameter<double> gain, period;
  Parameter<int> count;
  Parameter<bool> flag;
  Parameter<std::string> text, urdf;
  EnumParameter law;
  Input<msg::JointState> in;
  Output<msg::JointTorqueCommand> out;
};

TEST(Parameters, DefaultsAndDeclarationTable) {
  WithParams c;
  EXPECT_EQ(*c.gain, 2.0);
  EXPECT_EQ(*c.count, 3);
  EXPECT_TRUE(*c.flag);
  EXPECT_EQ(*c.text, "hello");
  EXPECT_EQ(c.law.value(), "paper");
  EXPECT_EQ(c.law.index(), 2);
  ASSERT_EQ(c.parameters().size(), 7u);
  EXPECT_EQ(c.parameters()[0]->name(), "gain");
  EXPECT_EQ(c.parameters()[0]->constraintText(), "[-10, 10]");
  EXPECT_EQ(c.parameters()[1]->constraintText(), "> 0");
  EXPECT_EQ(c.parameters()[2]->constraintText(), ">= 0");
  EXPECT_EQ(c.parameters()[5]->constraintText(), "one of osc|dls|paper");
  EXPECT_EQ(c.parameters()[1]->defaultText(), "0.001");
  EXPECT_TRUE(c.findParameter("urdf")->required());
  EXPECT_FALSE(c.findParameter("gain")->required());
  ASSERT_EQ(c.ports().size(), 2u);
  EXPECT_EQ(c.findPort("in")->type().name, "JointState");
  EXPECT_EQ(c.findPort("in")->type().dds_name, "singularis::msg::JointState");
  EXPECT_EQ(c.findPort("out")->direction(), PortDirection::kOutput);
  EXPECT_TRUE(c.findPort("out")->options().command);
  EXPECT_FALSE(c.findPort("in")->bound());
}

TEST(Parameters, StrictParsing) {
  WithParams c;
  std::string why;
  EXPECT_FALSE(c.gain.set("1o0", why));
  EXPECT_EQ(why, "'1o0' is not a number");
  EXPECT_FALSE(c.gain.set(" 1", why));
  EXPECT_FALSE(c.gain.set("", why));
  EXPECT_FALSE(c.gain.set("nan", why));
  EXPECT_EQ(why, "'nan' is not a finite number");
  EXPECT_FALSE(c.gain.set("12", why));
  EXPECT_EQ(why, "12 is out of range [-10, 10]");
  EXPECT_EQ(*c.gain, 2.0);  // unchanged after a refusal
  EXPECT_FALSE(c.gain.isSet());
  EXPECT_TRUE(c.gain.set("-2.5e0", why));
  EXPECT_EQ(*c.gain, -2.5);
  EXPECT_TRUE(c.gain.isSet());

  EXPECT_FALSE(c.period.set("0", why));
  EXPECT_EQ(why, "0 is out of range > 0");
  EXPECT_FALSE(c.count.set("2.5", why));
  EXPECT_EQ(why, "'2.5' is not an integer");
  EXPECT_FALSE(c.count.set("99999999999", why));
  EXPECT_EQ(why, "'99999999999' does not fit in an int");
  EXPECT_FALSE(c.count.set("-1", why));
  EXPECT_EQ(why, "-1 is out of range >= 0");
  EXPECT_TRUE(c.count.set("7", why));
  EXPECT_EQ(*c.count, 7);

  EXPECT_FALSE(c.flag.set("yes", why));
  EXPECT_EQ(why, "'yes' is not a boolean (true, false, 1 or 0)");
  EXPECT_TRUE(c.flag.set("0", why));
  EXPECT_FALSE(*c.flag);

  EXPECT_FALSE(c.law.set("Paper", why));
  EXPECT_EQ(why, "'Paper' is not one of osc|dls|paper");
  EXPECT_TRUE(c.law.set("dls", why));
  EXPECT_EQ(c.law.index(), 1);

  EXPECT_TRUE(c.urdf.set("robots/puma560.urdf", why));
  EXPECT_EQ(*c.urdf, "robots/puma560.urdf");
  c.urdf.reset();
  EXPECT_FALSE(c.urdf.isSet());
  EXPECT_EQ(*c.urdf, "");
}

class BadDefault final : public Component {
 public:
  BadDefault() { declareParameter(p, "p", 20.0, "", Range<double>::between(0.0, 10.0)); }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }
  Parameter<double> p;
};

class DuplicatePort final : public Component {
 public:
  DuplicatePort() {
    declareInput(a, "x", "");
    declareOutput(b, "x", "");
  }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }
  Input<msg::JointState> a;
  Output<msg::JointState> b;
};

class BadName final : public Component {
 public:
  BadName() { declareInput(a, "in-put", ""); }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }
  Input<msg::JointState> a;
};

TEST(Parameters, DeclarationErrorsThrowAtConstruction) {
  EXPECT_THROW(BadDefault(), std::logic_error);
  EXPECT_THROW(DuplicatePort(), std::logic_error);
  EXPECT_THROW(BadName(), std::logic_error);
}

}  // namespace
