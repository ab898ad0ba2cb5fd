// The shipped robot components: every type loads by name from the plugin, and each component run
// through ComponentHarness computes what its pure library computes on the same inputs.
#include "singularis/control/controller.hpp"
#include "singularis/control/generator.hpp"
#include "singularis/control/joint_observer.hpp"
#include "singularis/control/regions.hpp"
#include "singularis/control/scenario.hpp"
#include "singularis/control/tuning.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/testing.hpp"
#include "singularis/model/sensors.hpp"
#include "singularis/msg/JointState.h"
#include "singularis/msg/JointTorqueCommand.h"
#include "singularis/msg/ModelState.h"
#include "singularis/msg/RegionState.h"
#include "singularis/msg/TaskReference.h"
#include "singularis/plant/plant.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <gtest/gtest.h>

#include <set>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace singularis {
namespace {
using framework::ComponentHarness;
using framework::ComponentRegistry;
using framework::UpdateCode;

const char* const kTypes[] = {"kinematics", "region_detector", "osc_controller", "trajectory", "ode_plant", "metrics"};

void loadComponents(ComponentRegistry& registry) {
  std::vector<std::string> tried;
  const std::string path =
      ComponentRegistry::resolvePlugin("singularis_components", ".", {SINGULARIS_TEST_PLUGIN_DIR}, &tried);
  ASSERT_FALSE(path.empty()) << "libsingularis_components.so not found in " << SINGULARIS_TEST_PLUGIN_DIR;
  registry.loadPlugin(path);
}

TEST(RobotPlugin, EveryShippedComponentLoadsByName) {
  ComponentRegistry registry;
  ASSERT_NO_FATAL_FAILURE(loadComponents(registry));
  for (const char* type : kTypes) {
    SCOPED_TRACE(type);
    const ComponentRegistry::Entry* e = registry.find(type);
    ASSERT_NE(e, nullptr);
    EXPECT_NE(e->library.find("singularis_components"), std::string::npos);
    auto c = e->make();
    ASSERT_NE(c, nullptr);
    EXPECT_FALSE(c->ports().empty());
  }
  EXPECT_EQ(registry.typeNames().size(), std::size(kTypes));
}

constexpr double kTol = 1e-12;

// Runs the direct loop of `singularis sim` (pure libraries) for the wrist crossing with one control
// law, and beside it each component in a harness fed with the same inputs as messages; compares
// every output, every cycle.
class RobotComponentsWithLaw : public ::testing::TestWithParam<std::string> {};

TEST_P(RobotComponentsWithLaw, EachMatchesItsLibraryOnTheWristCrossing) {
  const std::string law = GetParam();
  ComponentRegistry registry;
  ASSERT_NO_FATAL_FAILURE(loadComponents(registry));
  const Scenario sc = loadScenario("wrist-crossing");
  const Model model = buildModelFromUrdfFile(sc.urdf);
  const int n = model.dof();
  const int frame = model.frameIndex(sc.frame);

  // The library side.
  PlantConfig pcfg;
  pcfg.dt = sc.dt;
  pcfg.friction = sc.friction;
  pcfg.limits = sc.limits;
  Plant plant(model, pcfg);
  plant.reset(sc.q0, sc.qd0);
  Data data(model);
  auto detector = makeSingularityModel(model, sc.regions);
  ControllerConfig ccfg;
  ASSERT_TRUE(parseController(law, ccfg));
  ccfg.friction_compensation = sc.friction;
  applyTunedConstants(model.name, law, ccfg);  // the robot's tuned constants, as sim and osc_controller apply them
  OperationalSpaceController controller(model, ccfg);
  JointObserver observer(model, frictionFor(ccfg));
  TrajectoryGenerator generator(replanConfigFor(ccfg));
  JointSensors sensors(model, sc.sensors, sc.dt);
  sensors.reset(plant.output().q, plant.output().qd);
  ModelState ms(n);
  RegionState rs;
  TaskReference ref;
  GeneratorStatus gs;
  ControllerStatus cs;
  VectorX tau(n);
  computeModelState(model, data, sc.q0, sc.qd0, frame, sc.offset, ms);
  generator.start(0.0, ms.X_WE, sc.moves);

  // The component side.
  ComponentHarness kin(registry, "kinematics"), det(registry, "region_detector"), osc(registry, "osc_controller"),
      trj(registry, "trajectory"), plt(registry, "ode_plant");
  // The scenario names the robot, the controlled point, the thresholds and the plant for all.
  for (ComponentHarness* h : {&kin, &det, &osc, &trj, &plt}) h->set("scenario", "wrist-crossing");
  osc.set("law", law);
  osc.set("friction_compensation", sc.friction ? "true" : "false");
  for (ComponentHarness* h : {&kin, &det, &osc, &trj, &plt}) {
    h->configure();
    h->activate();
  }
  // The plant writes the state of cycle 0 when activated.
  ASSERT_EQ(plt.written<msg::JointState>("state").size(), 1u);

  const int cycles = static_cast<int>(std::lround(sc.runDuration() / sc.dt));  // the whole run
  int active_cycles = 0;
  for (int k = 0; k < cycles; ++k) {
    SCOPED_TRACE("cycle " + std::to_string(k));
    const double t = static_cast<double>(k) * sc.dt;
    const PlantOutput& out = plant.output();
    if (k > 0) sensors.measure(out.q, out.qd);
    computeModelState(model, data, sensors.q(), sensors.qd(), frame, sc.offset, ms);
    observer.update(t, out.tau_applied, ms);
    detector->update(ms, rs);
    generator.update(t, ms, rs, ref, gs);
    controller.update(t, ms, rs, ref, tau, cs);
    if (rs.anyActive()) ++active_cycles;

    // ode_plant's state of cycle k: the measured q and estimated q̇ of the same sensor chain.
    const msg::JointState js = plt.written<msg::JointState>("state").back();
    ASSERT_EQ(js.stamp().cycle(), static_cast<std::uint64_t>(k));
    ASSERT_EQ(js.stamp().time(), t);
    for (int i = 0; i < n; ++i) {
      ASSERT_NEAR(js.q()[i], sensors.q()[i], kTol);
      ASSERT_NEAR(js.qd()[i], sensors.qd()[i], kTol);
      ASSERT_NEAR(js.tau_applied()[i], out.tau_applied[i], kTol);
    }
    // kinematics
    kin.push("state", js);
    ASSERT_EQ(kin.update(k, t), UpdateCode::kOk);
    const msg::ModelState mm = kin.written<msg::ModelState>("model").back();
    kin.clearWritten();
    ASSERT_EQ(mm.stamp().cycle(), static_cast<std::uint64_t>(k));
    for (int r = 0; r < 3; ++r) {
      ASSERT_NEAR(mm.p_WE_W()[r], ms.X_WE.p[r], kTol);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(mm.R_WE()[r][c], ms.X_WE.R(r, c), kTol);
    }
    for (int r = 0; r < 6; ++r) {
      ASSERT_NEAR(mm.twist()[r], ms.twist[r], kTol);
      ASSERT_NEAR(mm.Jdot_qd()[r], ms.Jdot_qd[r], kTol);
      for (int c = 0; c < n; ++c) ASSERT_NEAR(mm.J()[r][c], ms.J(r, c), kTol);
    }
    for (int r = 0; r < n; ++r) {
      ASSERT_NEAR(mm.b()[r], ms.b[r], kTol);
      ASSERT_NEAR(mm.g()[r], ms.g[r], kTol);
      for (int c = 0; c < n; ++c) ASSERT_NEAR(mm.A()[r][c], ms.A(r, c), kTol);
      // The joint observer's estimates, as the library's observer has them.
      ASSERT_NEAR(mm.qd_observed()[r], ms.qd_observed[r], kTol);
      ASSERT_NEAR(mm.disturbance()[r], ms.disturbance[r], kTol);
    }
    ASSERT_TRUE(mm.observed());
    // region_detector
    det.push("model", mm);
    ASSERT_EQ(det.update(k, t), UpdateCode::kOk);
    const msg::RegionState mr = det.written<msg::RegionState>("regions").back();
    det.clearWritten();
    ASSERT_EQ(mr.count(), rs.count);
    for (int i = 0; i < rs.count; ++i) {
      const Region& r = rs.regions[static_cast<std::size_t>(i)];
      const msg::Region& m = mr.regions()[static_cast<std::size_t>(i)];
      ASSERT_EQ(m.active(), r.active);
      ASSERT_EQ(m.type(), r.type);
      ASSERT_EQ(m.kind(), static_cast<int>(r.kind));
      ASSERT_NEAR(m.factor(), r.factor, kTol);
      ASSERT_EQ(m.threshold(), r.threshold);
      for (int j = 0; j < 6; ++j) ASSERT_NEAR(m.direction()[j], r.direction[j], kTol);
      for (int j = 0; j < n && j < r.grad.size(); ++j) ASSERT_NEAR(m.grad()[j], r.grad[j], kTol);
    }
    // trajectory
    trj.push("model", mm);
    trj.push("regions", mr);
    ASSERT_EQ(trj.update(k, t), UpdateCode::kOk);
    const msg::TaskReference mt = trj.written<msg::TaskReference>("ref").back();
    trj.clearWritten();
    for (int j = 0; j < 3; ++j) {
      ASSERT_NEAR(mt.p()[j], ref.p[j], kTol);
      ASSERT_NEAR(mt.v()[j], ref.v[j], kTol);
      ASSERT_NEAR(mt.a()[j], ref.a[j], kTol);
      ASSERT_NEAR(mt.w()[j], ref.w[j], kTol);
    }
    ASSERT_NEAR(mt.orientation()[0], ref.R.w(), kTol);
    ASSERT_NEAR(mt.orientation()[1], ref.R.x(), kTol);
    ASSERT_EQ(mt.replans(), static_cast<std::uint32_t>(gs.replans));
    // osc_controller
    osc.push("model", mm);
    osc.push("regions", mr);
    osc.push("ref", mt);
    ASSERT_EQ(osc.update(k, t), UpdateCode::kOk);
    const msg::JointTorqueCommand mc = osc.written<msg::JointTorqueCommand>("cmd").back();
    osc.clearWritten();
    ASSERT_EQ(mc.dof(), n);
    for (int i = 0; i < n; ++i) ASSERT_NEAR(mc.tau()[i], tau[i], kTol);
    ASSERT_EQ(mc.removed_directions(), cs.removed_directions);
    ASSERT_EQ(std::string(mc.source()), "under_test");
    // The command states its law's re-planning, which the trajectory follows from the next cycle.
    ASSERT_EQ(std::string(mc.law()), law);
    ASSERT_EQ(mc.replan().enabled(), generator.replan().enabled);
    trj.push("command", mc);
    // ode_plant steps on the command of cycle k
    plt.push("cmd", mc);
    // ... and says it is done after the scenario's last step.
    ASSERT_EQ(plt.update(k, t), k + 1 == cycles ? UpdateCode::kFinished : UpdateCode::kOk);
    plant.step(tau);
  }
  EXPECT_GT(active_cycles, 0) << "the run did not reach the wrist region: the test covers too little";
}

INSTANTIATE_TEST_SUITE_P(AllLaws, RobotComponentsWithLaw, ::testing::ValuesIn(controlLawNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string id = info.param;
                           for (char& c : id)
                             if (c == '-') c = '_';
                           return id;
                         });

// The component chain closed through the plant (kinematics, detector, osc_controller with `law`,
// trajectory with replan=auto, ode_plant) on a scenario. From cycle `switch_cycle` on, the trajectory
// is handed each command with the re-planning policy of `then_law` (what a switch to a controller
// of that law puts on the command topic). Returns the trajectory's re-plans before and after.
std::pair<int, int> replansAcrossPolicyChange(const ComponentRegistry& registry, const std::string& scenario,
                                              const std::string& law, const std::string& then_law,
                                              std::uint64_t switch_cycle) {
  const Scenario sc = loadScenario(scenario);
  ControllerConfig then_cfg;
  EXPECT_TRUE(parseController(then_law, then_cfg));
  const ReplanConfig then = replanConfigFor(then_cfg);
  ComponentHarness kin(registry, "kinematics"), det(registry, "region_detector"), osc(registry, "osc_controller"),
      trj(registry, "trajectory"), plt(registry, "ode_plant");
  for (ComponentHarness* h : {&kin, &det, &osc, &trj, &plt}) h->set("scenario", scenario);
  osc.set("law", law);
  for (ComponentHarness* h : {&kin, &det, &osc, &trj, &plt}) {
    h->configure();
    h->activate();
  }
  const auto cycles = static_cast<std::uint64_t>(std::lround(sc.runDuration() / sc.dt));
  std::uint32_t replans = 0, before = 0;
  for (std::uint64_t k = 0; k < cycles; ++k) {
    const double t = static_cast<double>(k) * sc.dt;
    kin.push("state", plt.written<msg::JointState>("state").back());
    plt.clearWritten();
    EXPECT_EQ(kin.update(k, t), UpdateCode::kOk);
    det.push("model", kin.written<msg::ModelState>("model").back());
    EXPECT_EQ(det.update(k, t), UpdateCode::kOk);
    trj.push("model", kin.written<msg::ModelState>("model").back());
    trj.push("regions", det.written<msg::RegionState>("regions").back());
    EXPECT_EQ(trj.update(k, t), UpdateCode::kOk);
    osc.push("model", kin.written<msg::ModelState>("model").back());
    osc.push("regions", det.written<msg::RegionState>("regions").back());
    osc.push("ref", trj.written<msg::TaskReference>("ref").back());
    EXPECT_EQ(osc.update(k, t), UpdateCode::kOk);
    replans = trj.written<msg::TaskReference>("ref").back().replans();
    if (k < switch_cycle) before = replans;
    msg::JointTorqueCommand cmd = osc.written<msg::JointTorqueCommand>("cmd").back();
    for (ComponentHarness* h : {&kin, &det, &osc, &trj}) h->clearWritten();
    plt.push("cmd", cmd);
    if (k + 1 >= switch_cycle) {
      cmd.law(then_law);
      cmd.replan().enabled(then.enabled);
      cmd.replan().from_desired(then.anchor == ReplanConfig::Anchor::SingularDirection);
      cmd.replan().only_when_ahead(then.only_when_ahead);
      cmd.replan().min_duration(then.min_duration);
      cmd.replan().max_speed(then.max_speed);
    }
    trj.push("command", cmd);
    const UpdateCode code = plt.update(k, t);
    if (code == UpdateCode::kFinished) break;
    EXPECT_EQ(code, UpdateCode::kOk);
  }
  return {static_cast<int>(before), static_cast<int>(replans - before)};
}

// The trajectory re-plans as the controller in charge asks on its command: the blend law re-plans
// at the shoulder crossing's type-1 exit; with the policy of a law that does not re-plan (dls) on
// the commands from the start, or from before the exit, the same run does not re-plan; a policy
// change after the exit leaves the re-plan already made.
TEST(RobotComponents, TrajectoryFollowsTheActiveControllersReplanning) {
  ComponentRegistry registry;
  ASSERT_NO_FATAL_FAILURE(loadComponents(registry));
  const std::uint64_t never = std::numeric_limits<std::uint64_t>::max();
  const auto own = replansAcrossPolicyChange(registry, "shoulder-crossing", "blend", "blend", never);
  ASSERT_GT(own.first, 0) << "blend does not re-plan on the shoulder crossing: the test covers nothing";
  EXPECT_EQ(replansAcrossPolicyChange(registry, "shoulder-crossing", "blend", "dls", 0), std::make_pair(0, 0));
  EXPECT_EQ(replansAcrossPolicyChange(registry, "shoulder-crossing", "dls", "dls", never).first, 0);
  // dls's commands at first, blend's from cycle 1: as if switched to blend before any exit.
  const auto switched = replansAcrossPolicyChange(registry, "shoulder-crossing", "dls", "blend", 1);
  EXPECT_EQ(switched.first, 0);
  EXPECT_GT(switched.second, 0) << "after the switch to blend's policy the trajectory did not re-plan";
}

// One joint observer per arm, in the joint-state path: a controller activated in the middle of a
// run (loaded for a switch, idle until then) commands at once, to the last bit, what a controller of
// the same law running since the start commands. Nothing of the friction handling (the joint rate,
// the disturbance estimate) lives in a controller to be handed over at a switch. The estimate the
// two apply is not small (the check would be empty otherwise).
TEST(RobotComponents, AControllerActivatedMidRunCommandsWhatTheOneRunningSinceTheStartDoes) {
  ComponentRegistry registry;
  ASSERT_NO_FATAL_FAILURE(loadComponents(registry));
  const std::string scenario = "wrist-crossing";
  const Scenario sc = loadScenario(scenario);
  ComponentHarness kin(registry, "kinematics"), det(registry, "region_detector"), trj(registry, "trajectory"),
      plt(registry, "ode_plant"), running(registry, "osc_controller"), late(registry, "osc_controller");
  for (ComponentHarness* h : {&kin, &det, &trj, &plt, &running, &late}) h->set("scenario", scenario);
  for (ComponentHarness* h : {&running, &late}) {
    h->set("law", "dls");
    h->set("transfer_time", "0");  // no take-over fade: the law's own torque from the first cycle
  }
  for (ComponentHarness* h : {&kin, &det, &trj, &plt, &running, &late}) h->configure();
  for (ComponentHarness* h : {&kin, &det, &trj, &plt, &running}) h->activate();
  const std::uint64_t activate_at = 1500, cycles = 3000;
  ASSERT_LT(cycles, static_cast<std::uint64_t>(std::lround(sc.runDuration() / sc.dt)));
  double worst = 0.0, largest_estimate = 0.0;
  int compared = 0;
  for (std::uint64_t k = 0; k < cycles; ++k) {
    SCOPED_TRACE("cycle " + std::to_string(k));
    const double t = static_cast<double>(k) * sc.dt;
    kin.push("state", plt.written<msg::JointState>("state").back());
    plt.clearWritten();
    ASSERT_EQ(kin.update(k, t), UpdateCode::kOk);
    const msg::ModelState mm = kin.written<msg::ModelState>("model").back();
    det.push("model", mm);
    ASSERT_EQ(det.update(k, t), UpdateCode::kOk);
    const msg::RegionState mr = det.written<msg::RegionState>("regions").back();
    trj.push("model", mm);
    trj.push("regions", mr);
    ASSERT_EQ(trj.update(k, t), UpdateCode::kOk);
    const msg::TaskReference mt = trj.written<msg::TaskReference>("ref").back();
    if (k == activate_at) late.activate();
    for (ComponentHarness* h : {&running, &late}) {
      if (h == &late && k < activate_at) continue;
      h->push("model", mm);
      h->push("regions", mr);
      h->push("ref", mt);
      ASSERT_EQ(h->update(k, t), UpdateCode::kOk);
    }
    const msg::JointTorqueCommand cmd = running.written<msg::JointTorqueCommand>("cmd").back();
    if (k >= activate_at) {
      const msg::JointTorqueCommand other = late.written<msg::JointTorqueCommand>("cmd").back();
      for (int i = 0; i < cmd.dof(); ++i) {
        worst = std::max(worst, std::abs(other.tau()[i] - cmd.tau()[i]));
        largest_estimate = std::max(largest_estimate, std::abs(mm.disturbance()[i]));
      }
      ++compared;
    }
    for (ComponentHarness* h : {&kin, &det, &trj, &running, &late}) h->clearWritten();
    trj.push("command", cmd);
    plt.push("cmd", cmd);
    ASSERT_EQ(plt.update(k, t), UpdateCode::kOk);
  }
  EXPECT_EQ(compared, static_cast<int>(cycles - activate_at));
  EXPECT_EQ(worst, 0.0);
  EXPECT_GT(largest_estimate, 5.0) << "the disturbance estimate is small: the test covers too little";
}

// A <budget> is checked by validate against the counters a component declares: the plant
// declares exactly the counters it reports.
TEST(RobotComponents, ThePlantDeclaresEveryCounterItReports) {
  ComponentRegistry registry;
  ASSERT_NO_FATAL_FAILURE(loadComponents(registry));
  ComponentHarness plt(registry, "ode_plant");
  plt.set("scenario", "wrist-crossing");
  plt.configure();
  std::set<std::string> reported, declared;
  for (const auto& [name, value] : plt.component().counters()) reported.insert(name);
  for (const framework::CounterSpec& c : plt.component().declaredCounters()) declared.insert(c.name);
  EXPECT_FALSE(reported.empty());
  EXPECT_EQ(reported, declared);
}

// Realtime mode: without a fresh command the plant repeats the last one, then holds, as
// Plant::stepNoCommand does.
TEST(RobotComponents, RealtimePlantStepsWithoutCommandAsThePlantDoes) {
  ComponentRegistry registry;
  ASSERT_NO_FATAL_FAILURE(loadComponents(registry));
  const Scenario sc = loadScenario("wrist-crossing");
  const Model model = buildModelFromUrdfFile(sc.urdf);
  PlantConfig pcfg;
  pcfg.dt = sc.dt;
  pcfg.friction = sc.friction;
  pcfg.command_timeout = 0.005;
  Plant plant(model, pcfg);
  plant.reset(sc.q0, sc.qd0);
  ComponentHarness plt(registry, "ode_plant");
  plt.context().time_mode = framework::TimeMode::kRealtime;
  plt.context().period = sc.dt;
  plt.set("scenario", "wrist-crossing");  // friction on, as the scenario says
  plt.set("command_timeout", "0.005");
  plt.configure();
  plt.activate();
  VectorX tau = VectorX::Constant(model.dof(), 0.5);
  msg::JointTorqueCommand cmd;
  cmd.dof(static_cast<std::uint16_t>(model.dof()));
  for (int i = 0; i < model.dof(); ++i) cmd.tau()[i] = tau[i];
  bool held = false;
  for (int k = 0; k < 20; ++k) {
    SCOPED_TRACE("cycle " + std::to_string(k));
    StepCode code;
    if (k == 0) {
      cmd.stamp().cycle(0);
      plt.push("cmd", cmd);
      code = plant.step(tau);
    } else {
      code = plant.stepNoCommand();
    }
    ASSERT_EQ(plt.update(k, k * sc.dt), UpdateCode::kOk);
    const msg::JointState js = plt.written<msg::JointState>("truth").back();
    ASSERT_EQ(js.status(), static_cast<int>(code));
    for (int i = 0; i < model.dof(); ++i) {
      ASSERT_NEAR(js.q()[i], plant.output().q[i], kTol);
      ASSERT_NEAR(js.qd()[i], plant.output().qd[i], kTol);
    }
    held = held || code == StepCode::kHoldTimeout;
  }
  EXPECT_TRUE(held);
}

TEST(RobotComponents, BadParametersAreRejected) {
  ComponentRegistry registry;
  ASSERT_NO_FATAL_FAILURE(loadComponents(registry));
  {
    // With a scenario, the plant and sensor settings are the scenario's: setting one as well is
    // refused at configure, naming the parameter (no silent second source of truth).
    ComponentHarness plt(registry, "ode_plant");
    plt.set("scenario", "wrist-crossing");
    plt.set("friction", "false");
    try {
      plt.configure();
      ADD_FAILURE() << "configure accepted 'friction' beside a scenario";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("parameter 'friction': given by the scenario"), std::string::npos) << e.what();
    }
  }
  // The robot is named once: with a scenario, a urdf, a controlled point or a region threshold set
  // as well must be the scenario's, else configure refuses, naming the parameter and the scenario.
  const auto refused = [&](const char* type, const char* parameter, const std::string& value, const char* why) {
    ComponentHarness h(registry, type);
    h.set("scenario", "ur5e-wrist-crossing");
    h.set(parameter, value);
    try {
      h.configure();
      ADD_FAILURE() << type << " accepted " << parameter << "=" << value << " beside the scenario";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("ur5e-wrist-crossing"), std::string::npos) << e.what();
    }
  };
  const std::string puma = loadScenario("wrist-crossing").urdf, ur5e = loadScenario("ur5e-wrist-crossing").urdf;
  for (const char* type : {"kinematics", "region_detector", "osc_controller", "ode_plant", "trajectory", "metrics"})
    refused(type, "urdf", puma, "parameter 'urdf'");
  refused("kinematics", "frame", "link3", "parameter 'frame'");
  refused("region_detector", "model", "puma", "parameter 'model'");
  refused("region_detector", "svd_threshold", "0.05", "parameter 'svd_threshold'");
  {
    // The scenario's own robot, named again, is accepted.
    ComponentHarness h(registry, "kinematics");
    h.set("scenario", "ur5e-wrist-crossing");
    h.set("urdf", ur5e);
    EXPECT_NO_THROW(h.configure());
  }
  {
    ComponentHarness trj(registry, "trajectory");
    try {
      trj.configure();
      ADD_FAILURE() << "trajectory configured without a scenario";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("needs a scenario"), std::string::npos) << e.what();
    }
  }
  ComponentHarness osc(registry, "osc_controller");
  EXPECT_THROW(osc.set("law", "nonsense"), std::invalid_argument);
  ComponentHarness kin(registry, "kinematics");
  kin.set("offset", "1 2");
  EXPECT_ANY_THROW(kin.configure());
  ComponentHarness plt(registry, "ode_plant");
  plt.set("urdf", "/nonexistent.urdf");
  EXPECT_ANY_THROW(plt.configure());
}

}  // namespace
}  // namespace singularis
