// A component library built outside components/, loaded by tests through a deployment that names
// it (<plugin library="singularis_test_toys"/>), exactly as a user's own library would be.
#include "singularis/framework/registry.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

namespace toys {

using namespace singularis::framework;
namespace msg = singularis::msg;

// A periodic source: q_i = step * k + i at cycle k, for `dof` joints.
class Counter final : public Component {
 public:
  Counter() {
    declareOutput(out_, "out", "a joint state whose angles count the cycles");
    declareParameter(dof_, "dof", 6, "joints in the state", Range<int>::between(1, msg::MAX_DOF));
    declareParameter(step_, "step", 1.0, "increment of each angle per cycle, rad", Range<double>::between(0.0, 100.0));
    declareParameter(stop_after_, "stop_after", 0, "finish after this many cycles (0: never)", Range<int>::atLeast(0));
  }
  UpdateCode update(const CycleInfo& cycle) noexcept override {
    msg::JointState& s = out_.sample();
    s.dof(static_cast<std::uint16_t>(*dof_));
    for (int i = 0; i < *dof_; ++i) s.q()[static_cast<std::size_t>(i)] = *step_ * static_cast<double>(cycle.cycle) + i;
    if (!out_.write()) return UpdateCode::kError;
    ++count_;
    return (*stop_after_ > 0 && count_ >= *stop_after_) ? UpdateCode::kFinished : UpdateCode::kOk;
  }

 private:
  Output<msg::JointState> out_;
  Parameter<int> dof_;
  Parameter<double> step_;
  Parameter<int> stop_after_;
  int count_ = 0;
};

// tau = gain * q (or -gain * q), triggered by each joint state.
class Scale final : public Component {
 public:
  Scale() {
    declareInput(in_, "in", "joint state to scale");
    declareInput(goal_, "goal", "unused; shows an optional input", PortOptions::optionalInput());
    declareOutput(out_, "out", "the scaled command", PortOptions::commandOutput());
    declareParameter(gain_, "gain", 2.0, "N m per rad", Range<double>::between(-10.0, 10.0));
    declareParameter(mode_, "mode", "scale", {"scale", "negate"}, "scale: gain * q; negate: -gain * q");
  }
  // A check of two parameters together, which no range can express.
  void checkParameters() const override {
    if (mode_.value() == "negate" && *gain_ == 0.0)
      throw ParameterError("gain", "0 with mode 'negate', which would negate nothing (expected a gain != 0)");
  }
  UpdateCode update(const CycleInfo&) noexcept override {
    const msg::JointState& s = in_.get();
    msg::JointTorqueCommand& c = out_.sample();
    const double g = mode_.index() == 0 ? *gain_ : -*gain_;
    c.dof(s.dof());
    for (std::size_t i = 0; i < msg::MAX_DOF; ++i) c.tau()[i] = g * s.q()[i];
    c.source(name().c_str());
    return out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Input<msg::JointState> in_;
  Input<msg::TaskReference> goal_;
  Output<msg::JointTorqueCommand> out_;
  Parameter<double> gain_;
  EnumParameter mode_;
};

// Reads commands and does nothing with them; has a required parameter.
class Logger final : public Component {
 public:
  Logger() {
    declareInput(in_, "in", "commands to look at");
    declareRequiredParameter(tag_, "tag", "a label for the log");
    declareParameter(verbose_, "verbose", false, "print each command (not real-time safe)");
  }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }

 private:
  Input<msg::JointTorqueCommand> in_;
  Parameter<std::string> tag_;
  Parameter<bool> verbose_;
};

// Fails where it is told to.
class Fail final : public Component {
 public:
  Fail() {
    declareOutput(out_, "out", "never written");
    declareParameter(where_, "fail_in", "none", {"none", "configure", "activate", "update", "cleanup"},
                     "the hook that fails (cleanup: it never returns, a stop that hangs)");
  }
  void onConfigure() override {
    if (where_.value() == "configure") throw std::runtime_error("told to fail in configure");
  }
  void onActivate() override {
    if (where_.value() == "activate") throw std::runtime_error("told to fail in activate");
  }
  UpdateCode update(const CycleInfo&) noexcept override {
    return where_.value() == "update" ? UpdateCode::kError : UpdateCode::kOk;
  }
  void onCleanup() override {
    if (where_.value() == "cleanup")
      while (true) std::this_thread::sleep_for(std::chrono::seconds(1));
  }

 private:
  Output<msg::JointState> out_;
  EnumParameter where_;
};

}  // namespace toys

SINGULARIS_PLUGIN(registry) {
  // The types of its ports: it uses the robot application's, from their library.
  singularis::robot_msgs::addTopicTypes(registry);
  registry.add<toys::Counter>("toy_counter", "periodic joint-state source");
  registry.add<toys::Scale>("toy_scale", "scales a joint state into a torque command");
  registry.add<toys::Logger>("toy_logger", "reads commands");
  registry.add<toys::Fail>("toy_fail", "fails in a chosen hook");
}
