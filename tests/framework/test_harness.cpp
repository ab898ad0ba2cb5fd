// The component harness: a component run without DDS, its outputs read back through CDR.
#include "singularis/framework/testing.hpp"
#include "test_components.hpp"

#include <gtest/gtest.h>

namespace {

using namespace singularis::framework;
namespace msg = singularis::msg;

TEST(Harness, RunsAComponentForChosenCycles) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ComponentHarness h(reg, "test_controller", "ctrl");
  h.set("kp", "4");
  EXPECT_THROW(h.set("kp", "4000"), std::invalid_argument);
  EXPECT_THROW(h.set("kq", "1"), std::invalid_argument);
  h.configure();
  h.activate();
  for (std::uint64_t k = 3; k <= 4; ++k) {
    msg::JointState s;
    s.stamp().cycle(k);
    s.q()[0] = 0.1 * static_cast<double>(k);
    msg::TaskReference r;
    r.stamp().cycle(k);
    r.p()[0] = 1.0;
    h.push("state", s);
    h.push("ref", r);
  }
  EXPECT_THROW(h.push("state", msg::TaskReference()), std::invalid_argument);
  ASSERT_EQ(h.update(3, 0.003), UpdateCode::kOk);  // the samples of cycle 3, although 4 arrived too
  ASSERT_EQ(h.update(4, 0.004), UpdateCode::kOk);
  const std::vector<msg::JointTorqueCommand> out = h.written<msg::JointTorqueCommand>("cmd");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].stamp().cycle(), 3u);
  EXPECT_DOUBLE_EQ(out[0].stamp().time(), 0.003);
  EXPECT_DOUBLE_EQ(out[0].tau()[0], 4.0 * (1.0 - 0.3));
  EXPECT_DOUBLE_EQ(out[1].tau()[0], 4.0 * (1.0 - 0.4));
  EXPECT_EQ(out[1].source().to_string(), "ctrl");
  EXPECT_EQ(dynamic_cast<fwtest::Controller&>(h.component()).mismatched_cycles, 0);
  EXPECT_THROW(h.written<msg::JointState>("cmd"), std::invalid_argument);
  h.clearWritten();
  EXPECT_TRUE(h.written<msg::JointTorqueCommand>("cmd").empty());
}

}  // namespace
