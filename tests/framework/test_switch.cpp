// Controller switching in the runtime: Runtime::requestSwitch (atomic at a cycle boundary, one
// command per cycle, take-over with the live inputs), its STRICT refusals (nothing changes), BEST_EFFORT,
// the switch service over DDS (request and reply topics, answered by exactly one process), a
// switch across processes (controllers in another process than the plant), and lockstep stall
// detection.
#include "singularis/framework/runtime.hpp"
#include "singularis/framework/service_client.hpp"
#include "singularis/msg/ControllerSwitchPubSubTypes.h"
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
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <random>
#include <thread>

extern char** environ;

namespace {

using namespace singularis::framework;
namespace fdds = eprosima::fastdds::dds;
namespace msg = singularis::msg;

using fwtest::lastCycle;
using fwtest::onDomain;
using fwtest::validated;
using fwtest::waitFor;

SwitchSpec to(std::vector<std::string> activate, std::vector<std::string> deactivate = {}, bool strict = true) {
  SwitchSpec s;
  s.activate = std::move(activate);
  s.deactivate = std::move(deactivate);
  s.strict = strict;
  return s;
}

// Every cycle the plant ran got exactly one command, from the member the switch log says was
// active then.
void expectOneCommandPerCycle(const fwtest::Plant& plant, const std::vector<SwitchRecord>& log,
                              const std::string& first) {
  std::size_t next = 0;
  std::string active = first;
  for (std::size_t k = 0; k < plant.cycles_seen.size(); ++k) {
    ASSERT_EQ(plant.cycles_seen[k], k);
    while (next < log.size() && log[next].effective_cycle <= k) active = log[next++].to;
    ASSERT_EQ(plant.commands_per_cycle[k], 1) << "cycle " << k;
    ASSERT_EQ(plant.sources[k], active) << "cycle " << k;
  }
}

TEST(Switch, RandomSwitchesAreAtomicAtACycleBoundary) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/switch3.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(160));
  rt.start();
  std::mt19937 rng(7);
  std::string active = "ctrl_a";
  int made = 0;
  for (int i = 0; i < 100 && lastCycle(rt, "plant") < 18000; ++i) {
    const std::uint64_t target = lastCycle(rt, "plant") + std::uniform_int_distribution<int>(1, 60)(rng);
    waitFor([&] { return lastCycle(rt, "plant") >= target; }, 5.0);
    const std::string next = active == "ctrl_a" ? "ctrl_b" : "ctrl_a";
    const SwitchOutcome o = rt.requestSwitch(i % 2 ? to({next}, {active}) : to({next}));
    if (!o.done && lastCycle(rt, "plant") >= 19990) break;  // the run ended
    ASSERT_TRUE(o.done) << o.reason;
    ASSERT_EQ(o.activated, std::vector<std::string>{next});
    ASSERT_EQ(o.deactivated, std::vector<std::string>{active});
    EXPECT_GT(o.effective_cycle, o.requested_cycle);
    EXPECT_LE(o.effective_cycle, o.requested_cycle + 2);  // the first cycle no member had started
    active = next;
    ++made;
  }
  // How many switches fit in the 20,000 lockstep cycles depends on how fast the loop runs against
  // this thread (5 seen with builds running beside the test); the checks that matter are that every
  // one was atomic (below). Volume is the soak test's job (tests/switch: 1,000 switches).
  EXPECT_GE(made, 3);
  ASSERT_EQ(rt.wait(60.0), Runtime::WaitResult::kFinished);
  rt.stop();
  const auto* plant = dynamic_cast<fwtest::Plant*>(rt.find("plant"));
  ASSERT_NE(plant, nullptr);
  ASSERT_EQ(plant->cycles_seen.size(), 20000u);
  const std::vector<SwitchRecord> log = rt.switchLog();
  ASSERT_EQ(log.size(), static_cast<std::size_t>(made));
  expectOneCommandPerCycle(*plant, log, "ctrl_a");
  // The incoming member took over at the switch cycle, with that cycle's inputs.
  const auto* b = dynamic_cast<const fwtest::Controller*>(rt.find("ctrl_b"));
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->take_overs, (made + 1) / 2);
  EXPECT_TRUE(b->took_over_with_inputs);
  EXPECT_EQ(b->mismatched_cycles, 0);
  // Status and report: who is active, since when, how many switches.
  const std::vector<SwitchGroupReport> groups = rt.switchGroups();
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].name, "controllers");
  EXPECT_EQ(groups[0].switches, static_cast<std::uint64_t>(made));
  const std::string text = formatReport(rt.report());
  EXPECT_NE(text.find("switch group 'controllers' (process 'main'): '" + active + "' active since cycle " +
                      std::to_string(log.back().effective_cycle) + ", " + std::to_string(made) + " switches"),
            std::string::npos)
      << text;
}

TEST(Switch, StrictRefusalsChangeNothing) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/switch3.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(161));
  rt.start();
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= 20; }, 10.0));
  const struct {
    SwitchSpec spec;
    const char* why;
  } cases[] = {
      {to({"nobody"}), "no component 'nobody' in deployment 'switch3'"},
      {to({"ctrl_a"}), "component 'ctrl_a' is already active"},
      {to({"ctrl_c"}), "component 'ctrl_c': onActivate failed: the gains are not calibrated"},
      {to({}, {"ctrl_a"}), "deactivating 'ctrl_a' without activating another member of switch group 'controllers' "
                           "would leave its command topic without a writer"},
      {to({"ctrl_b"}, {"ctrl_c"}), "component 'ctrl_c' is not active (the active member of switch group "
                                   "'controllers' is 'ctrl_a')"},
      {to({"ctrl_b", "ctrl_c"}), "components 'ctrl_b' and 'ctrl_c' of switch group 'controllers' cannot both be "
                                 "activated"},
      {to({"reference"}), "component 'reference' is in no switch group"},
      {to({"ctrl_b", "nobody"}), "no component 'nobody'"},
  };
  for (const auto& c : cases) {
    const SwitchOutcome o = rt.requestSwitch(c.spec);
    EXPECT_FALSE(o.done) << c.why;
    EXPECT_NE(o.reason.find(c.why), std::string::npos) << "reason: " << o.reason << "\nexpected: " << c.why;
    EXPECT_TRUE(o.activated.empty()) << c.why;
    EXPECT_EQ(rt.state("ctrl_a"), LifecycleState::kActive) << c.why;
    EXPECT_EQ(rt.state("ctrl_b"), LifecycleState::kInactive) << c.why;
    EXPECT_EQ(rt.state("ctrl_c"), LifecycleState::kInactive) << c.why;
  }
  EXPECT_TRUE(rt.switchLog().empty());
  const auto* b = dynamic_cast<const fwtest::Controller*>(rt.find("ctrl_b"));
  EXPECT_EQ(b->take_overs, 0);

  // BEST_EFFORT: what can be done is done, the rest is reported.
  SwitchOutcome o = rt.requestSwitch(to({"ctrl_b", "nobody"}, {}, false));
  EXPECT_FALSE(o.done);
  EXPECT_EQ(o.activated, std::vector<std::string>{"ctrl_b"});
  EXPECT_EQ(o.deactivated, std::vector<std::string>{"ctrl_a"});
  EXPECT_NE(o.reason.find("no component 'nobody'"), std::string::npos) << o.reason;
  EXPECT_EQ(rt.state("ctrl_b"), LifecycleState::kActive);
  // BEST_EFFORT with nothing possible: nothing changes.
  o = rt.requestSwitch(to({"ctrl_c"}, {}, false));
  EXPECT_FALSE(o.done);
  EXPECT_TRUE(o.activated.empty());
  EXPECT_NE(o.reason.find("onActivate failed"), std::string::npos) << o.reason;
  EXPECT_EQ(rt.state("ctrl_b"), LifecycleState::kActive);
  EXPECT_EQ(rt.state("ctrl_c"), LifecycleState::kInactive);
  ASSERT_EQ(rt.wait(60.0), Runtime::WaitResult::kFinished);
  rt.stop();
  const auto* plant = dynamic_cast<fwtest::Plant*>(rt.find("plant"));
  expectOneCommandPerCycle(*plant, rt.switchLog(), "ctrl_a");
}

// A raw DDS client of the switch service, as any DDS application would write it.
class DdsClient {
 public:
  explicit DdsClient(int domain) : dds_(domain, kSwitchRequestTopic, kSwitchReplyTopic) {}
  // Waits until `n` services matched both ways.
  bool matched(int n) { return dds_.matched(n, 10.0); }
  // Every process's reply to request `id` (each answering process once).
  std::vector<msg::SwitchReply> ask(std::uint64_t id, std::vector<std::string> activate, double wait_s = 4.0) {
    msg::SwitchRequest r;
    r.request_id(id);
    r.client("test");
    for (const auto& a : activate) r.activate().push_back(a);
    r.strictness(msg::SWITCH_STRICT);
    r.timeout(2.0);
    dds_.send(r);
    std::vector<msg::SwitchReply> replies;
    auto end = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                       std::chrono::duration<double>(wait_s));
    auto resend = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (std::chrono::steady_clock::now() < end) {
      // As singularis switch does: the same request again (answered once, its reply repeated).
      if (replies.empty() && std::chrono::steady_clock::now() > resend) {
        dds_.send(r);
        resend += std::chrono::seconds(1);
      }
      dds_.takeReplies([&](const msg::SwitchReply& p) {
        if (p.request_id() != id) return;
        // After the first reply, 0.3 s more: a second one (from another process) would show.
        if (replies.empty()) end = std::min(end, std::chrono::steady_clock::now() + std::chrono::milliseconds(300));
        // A resent request (no reply within 1 s on a loaded machine) is answered again with the
        // same reply by the same process: count each answering process once, and check that a
        // repeated reply says the same.
        bool repeat = false;
        for (const auto& q : replies)
          if (q.process() == p.process()) {
            repeat = true;
            EXPECT_EQ(q.done(), p.done());
            EXPECT_EQ(q.effective_cycle(), p.effective_cycle());
          }
        if (!repeat) replies.push_back(p);
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return replies;
  }

 private:
  SwitchClient dds_;
};

// The controllers in another operating-system process than the plant; requests over DDS from a
// third participant; each request is answered by exactly one process (the one hosting the group;
// the first one for names the deployment does not know).
TEST(Switch, OverDdsAcrossProcesses) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/switch_split.xml", reg);
  const std::string host = FWTEST_HOST;
  std::vector<std::string> args = {host, std::string(FWTEST_DIR) + "/good/switch_split.xml", "control_side", "162",
                                   "--timeout", "60"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, host.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  DdsClient client(162);
  Runtime plant_side(v.deployment, "plant_side", reg, onDomain(162));
  plant_side.start();
  ASSERT_TRUE(client.matched(2));
  ASSERT_TRUE(waitFor([&] { return lastCycle(plant_side, "plant") >= 100; }, 10.0));
  std::vector<SwitchRecord> log;  // from the replies

  auto replies = client.ask(1, {"ctrl_b"});
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(replies[0].done()) << replies[0].reason().to_string();
  EXPECT_EQ(replies[0].process().to_string(), "control_side");
  EXPECT_EQ(replies[0].client().to_string(), "test");
  ASSERT_EQ(replies[0].activated().size(), 1u);
  EXPECT_EQ(replies[0].activated()[0].to_string(), "ctrl_b");
  ASSERT_EQ(replies[0].deactivated().size(), 1u);
  EXPECT_EQ(replies[0].deactivated()[0].to_string(), "ctrl_a");
  EXPECT_GT(replies[0].effective_cycle(), replies[0].requested_cycle());
  EXPECT_GT(replies[0].latency(), 0.0);
  log.push_back({"controllers", "ctrl_a", "ctrl_b", replies[0].requested_cycle(), replies[0].effective_cycle(), 0.0});

  replies = client.ask(2, {"ctrl_c"});
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_FALSE(replies[0].done());
  EXPECT_NE(replies[0].reason().to_string().find("onActivate failed"), std::string::npos);

  replies = client.ask(3, {"nobody"});
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_FALSE(replies[0].done());
  EXPECT_EQ(replies[0].process().to_string(), "plant_side");  // the first process answers unknown names
  EXPECT_NE(replies[0].reason().to_string().find("no component 'nobody'"), std::string::npos);

  replies = client.ask(4, {"ctrl_a"});
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(replies[0].done()) << replies[0].reason().to_string();
  log.push_back({"controllers", "ctrl_b", "ctrl_a", replies[0].requested_cycle(), replies[0].effective_cycle(), 0.0});
  const std::uint64_t last = log.back().effective_cycle;
  ASSERT_TRUE(waitFor([&] { return lastCycle(plant_side, "plant") >= last + 100; }, 10.0));
  plant_side.stop();
  kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  const auto* plant = dynamic_cast<fwtest::Plant*>(plant_side.find("plant"));
  ASSERT_GT(plant->cycles_seen.size(), last + 100);
  expectOneCommandPerCycle(*plant, log, "ctrl_a");
}

// Lockstep: when no command comes (no member of the group active), the plant never steps; wait()
// reports the stall instead of hanging.
TEST(Switch, LockstepStallIsReported) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/switch3.xml", reg);
  for (ProcessSpec& p : v.deployment.processes)
    for (ComponentSpec& c : p.components)
      if (c.name == "ctrl_a") c.start_active = false;
  RuntimeOptions o = onDomain(163);
  o.stall_timeout = 0.5;
  Runtime rt(v.deployment, "main", reg, o);
  rt.start();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(rt.wait(10.0), Runtime::WaitResult::kError);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_NE(rt.waitReason().find("is stalled: no component ran a cycle for"), std::string::npos) << rt.waitReason();
  // A switch cannot be applied either: it times out, and nothing changes.
  SwitchSpec s = to({"ctrl_b"});
  s.timeout = 0.3;
  const SwitchOutcome out = rt.requestSwitch(s);
  EXPECT_FALSE(out.done);
  EXPECT_NE(out.reason.find("ran no cycle within"), std::string::npos) << out.reason;
  EXPECT_EQ(rt.state("ctrl_b"), LifecycleState::kInactive);
  rt.stop();
}

// ---- loading a controller into the running deployment (singularis switch --load) ----

// A <component> fragment for a test controller of group "controllers".
std::string controllerFragment(const std::string& name, const std::string& extra = "",
                               const std::string& state_topic = "state", const std::string& type = "test_controller",
                               const std::string& state_attr = " state=\"inactive\"") {
  return "    <component type=\"" + type + "\" name=\"" + name + "\" group=\"controllers\"" + state_attr +
         ">\n"
         "      <trigger inputs=\"state ref\"/>\n"
         "      <param name=\"kp\" value=\"7\"/>\n" +
         extra +
         "      <input port=\"state\" topic=\"" + state_topic +
         "\" qos=\"lockstep\"/>\n"
         "      <input port=\"ref\" topic=\"ref\" qos=\"lockstep\"/>\n"
         "      <output port=\"cmd\" topic=\"cmd\" qos=\"lockstep_command\"/>\n"
         "    </component>\n";
}

int commandsFrom(const fwtest::Plant& plant, const std::string& source) {
  return static_cast<int>(std::count(plant.sources.begin(), plant.sources.end(), source));
}

// Refused loads: each with a reason naming the problem, and nothing changes.
void expectRefusedLoads(Runtime& rt, std::size_t components) {
  const struct {
    std::string fragment;
    std::vector<std::string> why;
  } cases[] = {
      {controllerFragment("ctrl_x", "", "state", "no_such_controller"),
       {"fragment:1:", "component 'ctrl_x'", "unknown component type 'no_such_controller'"}},
      {controllerFragment("ctrl_x", "", "ref"),
       {"fragment:4:", "component 'ctrl_x' port 'state'", "bound to topic 'ref' of type TaskReference, but the port's "
                                                          "type is JointState"}},
      {controllerFragment("ctrl_b"), {"component name 'ctrl_b' is already used in deployment 'switch3'"}},
      {controllerFragment("ctrl_x", "      <param name=\"fail_configure\" value=\"true\"/>\n"),
       {"component 'ctrl_x' (type test_controller): onConfigure failed: the model file cannot be read; not loaded"}},
      {controllerFragment("ctrl_x", "", "state", "test_controller", ""),
       {"two active writers on command topic 'cmd'"}},
      {controllerFragment("ctrl_x", "      <param name=\"fail_activate\" value=\"maybe\"/>\n"),
       {"fragment:4:", "parameter 'fail_activate'"}},
  };
  for (const auto& c : cases) {
    const LoadOutcome o = rt.loadComponent(c.fragment);
    EXPECT_FALSE(o.done) << c.fragment;
    for (const std::string& w : c.why)
      EXPECT_NE(o.reason.find(w), std::string::npos) << o.reason << "\nexpected: " << w;
    EXPECT_EQ(rt.find("ctrl_x"), nullptr);
    EXPECT_EQ(rt.report().size(), components);
    EXPECT_EQ(rt.state("ctrl_a"), LifecycleState::kActive);
    EXPECT_EQ(rt.state("ctrl_b"), LifecycleState::kInactive);
  }
}

// A controller loaded into a running lockstep deployment (a thread of its own), switched to and
// back: one command per cycle across both switches, its commands reach the plant; refusals change nothing.
TEST(Load, LoadedControllerIsSwitchedToAndRefusalsChangeNothing) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/switch3.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(230));
  rt.start();
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= 20; }, 10.0));
  expectRefusedLoads(rt, 5);
  LoadOutcome o = rt.loadComponent(controllerFragment("ctrl_d"));
  ASSERT_TRUE(o.done) << o.reason;
  EXPECT_EQ(o.component, "ctrl_d");
  EXPECT_EQ(rt.state("ctrl_d"), LifecycleState::kInactive);
  EXPECT_EQ(rt.report().size(), 6u);
  // Its name is now taken too.
  o = rt.loadComponent(controllerFragment("ctrl_d"));
  EXPECT_FALSE(o.done);
  EXPECT_NE(o.reason.find("component name 'ctrl_d' is already used"), std::string::npos) << o.reason;
  const std::uint64_t before = lastCycle(rt, "plant");
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= before + 50; }, 10.0));
  // (a generous timeout: on a loaded 2-core machine a lockstep cycle can take long)
  SwitchSpec to_d = to({"ctrl_d"});
  to_d.timeout = 20.0;
  SwitchOutcome s = rt.requestSwitch(to_d);
  ASSERT_TRUE(s.done) << s.reason;
  EXPECT_EQ(s.deactivated, std::vector<std::string>{"ctrl_a"});
  EXPECT_LE(s.effective_cycle, s.requested_cycle + 2);
  const std::uint64_t at = s.effective_cycle;
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= at + 200; }, 10.0));
  SwitchSpec back = to({"ctrl_a"}, {"ctrl_d"});
  back.timeout = 20.0;
  s = rt.requestSwitch(back);
  ASSERT_TRUE(s.done) << s.reason;
  ASSERT_EQ(rt.wait(60.0), Runtime::WaitResult::kFinished);
  rt.stop();
  const auto* plant = dynamic_cast<fwtest::Plant*>(rt.find("plant"));
  ASSERT_NE(plant, nullptr);
  ASSERT_EQ(plant->cycles_seen.size(), 20000u);
  expectOneCommandPerCycle(*plant, rt.switchLog(), "ctrl_a");
  EXPECT_GE(commandsFrom(*plant, "ctrl_d"), 200);
  const auto* d = dynamic_cast<const fwtest::Controller*>(rt.find("ctrl_d"));
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->take_overs, 1);
  EXPECT_TRUE(d->took_over_with_inputs);
  EXPECT_EQ(d->mismatched_cycles, 0);
}

// A raw DDS client of the load service.
class DdsLoadClient {
 public:
  explicit DdsLoadClient(int domain) : dds_(domain, kLoadRequestTopic, kLoadReplyTopic) {}
  bool matched() { return dds_.matched(1, 10.0); }
  std::optional<msg::LoadReply> load(std::uint64_t id, const std::string& process, const std::string& fragment) {
    msg::LoadRequest r;
    r.request_id(id);
    r.client("test");
    r.process(process.c_str());
    r.fragment(fragment.c_str());
    r.timeout(5.0);
    return askUntilAnswered(dds_, r, id, "test", 5.0);
  }

 private:
  LoadClient dds_;
};

// The shared executor: a data-triggered controller loaded over DDS is adopted by the process's
// executor thread (its inputs and its command delivered locally, as the declared ones'), then
// switched to over DDS: one command per cycle across the switches.
TEST(Load, OverDdsOntoTheSharedExecutor) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/switch_shared.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(231));
  rt.start();
  DdsLoadClient loader(231);
  DdsClient switcher(231);
  ASSERT_TRUE(loader.matched());
  ASSERT_TRUE(switcher.matched(1));
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= 20; }, 10.0));
  auto reply = loader.load(1, "nowhere", controllerFragment("ctrl_c"));
  ASSERT_TRUE(reply);
  EXPECT_FALSE(reply->done());
  EXPECT_NE(reply->reason().to_string().find("no process 'nowhere' in deployment 'switch_shared'"), std::string::npos)
      << reply->reason().to_string();
  reply = loader.load(2, "main", controllerFragment("ctrl_c", "", "state", "no_such_controller"));
  ASSERT_TRUE(reply);
  EXPECT_FALSE(reply->done());
  EXPECT_NE(reply->reason().to_string().find("unknown component type 'no_such_controller'"), std::string::npos)
      << reply->reason().to_string();
  EXPECT_EQ(rt.report().size(), 4u);
  reply = loader.load(3, "main", controllerFragment("ctrl_c"));
  ASSERT_TRUE(reply);
  ASSERT_TRUE(reply->done()) << reply->reason().to_string();
  EXPECT_EQ(reply->component_name().to_string(), "ctrl_c");
  EXPECT_EQ(reply->process().to_string(), "main");
  EXPECT_EQ(rt.state("ctrl_c"), LifecycleState::kInactive);
  const std::uint64_t before = lastCycle(rt, "plant");
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= before + 50; }, 10.0)) << before;
  auto replies = switcher.ask(10, {"ctrl_c"});
  ASSERT_EQ(replies.size(), 1u);
  ASSERT_TRUE(replies[0].done()) << replies[0].reason().to_string();
  const std::uint64_t at = replies[0].effective_cycle();
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= at + 200; }, 10.0));
  replies = switcher.ask(11, {"ctrl_b"});
  ASSERT_EQ(replies.size(), 1u);
  ASSERT_TRUE(replies[0].done()) << replies[0].reason().to_string();
  const std::uint64_t back = replies[0].effective_cycle();
  ASSERT_TRUE(waitFor([&] { return lastCycle(rt, "plant") >= back + 200; }, 10.0));
  EXPECT_EQ(rt.wait(0.0), Runtime::WaitResult::kTimeout) << rt.waitReason();  // running, nothing in error
  rt.stop();
  const auto* plant = dynamic_cast<fwtest::Plant*>(rt.find("plant"));
  ASSERT_NE(plant, nullptr);
  ASSERT_GE(plant->cycles_seen.size(), back + 200);
  expectOneCommandPerCycle(*plant, rt.switchLog(), "ctrl_a");
  EXPECT_GE(commandsFrom(*plant, "ctrl_c"), 200);
  const auto* c = dynamic_cast<const fwtest::Controller*>(rt.find("ctrl_c"));
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->take_overs, 1);
  EXPECT_TRUE(c->took_over_with_inputs);
  EXPECT_EQ(c->mismatched_cycles, 0);
}

}  // namespace
