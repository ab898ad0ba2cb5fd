// Components registered in-process by the framework tests (the plugin test uses a real plugin).
#pragma once

#include "singularis/framework/registry.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <stdexcept>
#include <vector>

namespace fwtest {

using namespace singularis::framework;
namespace msg = singularis::msg;

// A toy lockstep plant: publishes the state of cycle 0 when activated, then, for each command of
// cycle k, integrates q += dt * tau and publishes the state of cycle k + 1. Records, per cycle,
// the command's source and how many commands of that cycle arrived.
class Plant final : public Component {
 public:
  Plant() {
    declareInput(cmd_, "cmd", "torque command of the cycle");
    declareOutput(state_, "state", "joint state");
    declareParameter(cycles_, "cycles", 100, "finish after this many steps", Range<int>::atLeast(1));
    declareParameter(dt_, "dt", 0.001, "step, s", Range<double>::above(0.0));
  }
  void onConfigure() override {
    sources.reserve(static_cast<std::size_t>(*cycles_) + 8);
    commands_per_cycle.reserve(static_cast<std::size_t>(*cycles_) + 8);
    tau0.reserve(static_cast<std::size_t>(*cycles_) + 8);
    cycles_seen.reserve(static_cast<std::size_t>(*cycles_) + 8);
  }
  void onActivate() override {
    state_.sample().dof(2);
    state_.sample().q()[0] = 0.0;
    state_.sample().q()[1] = 1.0;
    if (!state_.write(0, 0.0)) throw std::runtime_error("could not write the initial state");
  }
  UpdateCode update(const CycleInfo& c) noexcept override {
    int n = 0;
    cmd_.forEachNew([&](const msg::JointTorqueCommand& m) { n += m.stamp().cycle() == c.cycle; });
    const msg::JointTorqueCommand& cmd = cmd_.get();
    if (sources.size() < sources.capacity()) {
      sources.push_back(cmd.source().to_string());
      commands_per_cycle.push_back(n);
      tau0.push_back(cmd.tau()[0]);
      cycles_seen.push_back(c.cycle);
    }
    msg::JointState& s = state_.sample();
    for (int i = 0; i < 2; ++i) s.q()[static_cast<std::size_t>(i)] += *dt_ * cmd.tau()[static_cast<std::size_t>(i)];
    s.tau_applied() = cmd.tau();
    const std::uint64_t next = c.cycle + 1;
    if (!state_.write(next, static_cast<double>(next) * *dt_)) return UpdateCode::kError;
    return next >= static_cast<std::uint64_t>(*cycles_) ? UpdateCode::kFinished : UpdateCode::kOk;
  }

  std::vector<std::string> sources;  // to_string allocates: the vectors are reserved, the strings are short (SSO)
  std::vector<int> commands_per_cycle;
  std::vector<double> tau0;
  std::vector<std::uint64_t> cycles_seen;

 private:
  Input<msg::JointTorqueCommand> cmd_;
  Output<msg::JointState> state_;
  Parameter<int> cycles_;
  Parameter<double> dt_;
};

// The reference of cycle k: p_x = 0.5 + offset. With drop_count > 0, the references of cycles
// [drop_from, drop_from + drop_count) are not written (samples lost on the way, as a reader that
// fell behind its KEEP_LAST history loses them). With lag L > 0, the update of cycle k writes the
// reference of cycle k - L (none before cycle L): a writer in another process whose samples come
// late, as a delayed Fast DDS listener thread delivers them.
class Reference final : public Component {
 public:
  Reference() {
    declareInput(state_, "state", "joint state");
    declareOutput(ref_, "ref", "task reference");
    declareParameter(offset_, "offset", 0.0, "added to p_x, m");
    declareParameter(drop_from_, "drop_from", 0, "first cycle not written", Range<int>::atLeast(0));
    declareParameter(drop_count_, "drop_count", 0, "cycles not written", Range<int>::atLeast(0));
    declareParameter(lag_, "lag", 0, "cycles by which the reference written lags the update", Range<int>::atLeast(0));
  }
  UpdateCode update(const CycleInfo& c) noexcept override {
    const auto from = static_cast<std::uint64_t>(*drop_from_);
    if (c.cycle >= from && c.cycle < from + static_cast<std::uint64_t>(*drop_count_)) return UpdateCode::kOk;
    ref_.sample().p()[0] = 0.5 + *offset_;
    const auto lag = static_cast<std::uint64_t>(*lag_);
    if (lag == 0) return ref_.write() ? UpdateCode::kOk : UpdateCode::kError;
    if (c.cycle < lag) return UpdateCode::kOk;
    return ref_.write(c.cycle - lag, c.time) ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Input<msg::JointState> state_;
  Output<msg::TaskReference> ref_;
  Parameter<double> offset_;
  Parameter<int> drop_from_;
  Parameter<int> drop_count_;
  Parameter<int> lag_;
};

// Watches a loop from beside it: triggered by the state and the reference of a cycle, writes
// nothing, records the cycles it ran.
class Watch final : public Component {
 public:
  Watch() {
    declareInput(state_, "state", "joint state");
    declareInput(ref_, "ref", "task reference");
    declareParameter(capacity_, "capacity", 1000, "cycles recorded at most", Range<int>::atLeast(1));
  }
  void onConfigure() override { cycles.reserve(static_cast<std::size_t>(*capacity_)); }
  UpdateCode update(const CycleInfo& c) noexcept override {
    if (state_.cycle() != c.cycle || ref_.cycle() != c.cycle) ++mismatched_cycles;
    if (cycles.size() < cycles.capacity()) cycles.push_back(c.cycle);
    return UpdateCode::kOk;
  }
  std::vector<std::uint64_t> cycles;
  int mismatched_cycles = 0;

 private:
  Input<msg::JointState> state_;
  Input<msg::TaskReference> ref_;
  Parameter<int> capacity_;
};

// tau_i = kp (p_x - q_i): needs the state and the reference of the same cycle.
class Controller final : public Component {
 public:
  Controller() {
    declareInput(state_, "state", "joint state");
    declareInput(ref_, "ref", "task reference");
    declareOutput(cmd_, "cmd", "torque command", PortOptions::commandOutput());
    declareParameter(kp_, "kp", 10.0, "gain, N m per rad", Range<double>::between(0.0, 1000.0));
    declareParameter(fail_activate_, "fail_activate", false, "onActivate throws (a controller that cannot start)");
    declareParameter(fail_configure_, "fail_configure", false, "onConfigure throws (a controller that cannot load)");
  }
  void onConfigure() override {
    if (*fail_configure_) throw std::runtime_error("the model file cannot be read");
  }
  void onActivate() override {
    if (*fail_activate_) throw std::runtime_error("the gains are not calibrated");
    ++activations;
    // received() (atomic), not valid(): during a switch onActivate runs on the requesting thread
    // while this component's thread still takes its inputs (component.hpp); the selected sample
    // is that thread's. A CI run saw valid() false once.
    activated_with_state = state_.received() > 0;
  }
  void onTakeOver(const CycleInfo& c) noexcept override {
    ++take_overs;
    take_over_cycle = c.cycle;
    took_over_with_inputs = state_.cycle() == c.cycle && ref_.cycle() == c.cycle;
  }
  UpdateCode update(const CycleInfo& c) noexcept override {
    if (state_.cycle() != c.cycle || ref_.cycle() != c.cycle) ++mismatched_cycles;
    msg::JointTorqueCommand& cmd = cmd_.sample();
    cmd.dof(2);
    for (std::size_t i = 0; i < 2; ++i) cmd.tau()[i] = *kp_ * (ref_->p()[0] - state_->q()[i]);
    cmd.source(name().c_str());
    return cmd_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }
  int activations = 0;
  bool activated_with_state = false;
  int mismatched_cycles = 0;
  int take_overs = 0;
  std::uint64_t take_over_cycle = 0;
  bool took_over_with_inputs = false;

 private:
  Input<msg::JointState> state_;
  Input<msg::TaskReference> ref_;
  Output<msg::JointTorqueCommand> cmd_;
  Parameter<double> kp_;
  Parameter<bool> fail_activate_;
  Parameter<bool> fail_configure_;
};

// A periodic source of commands: tau = [cycle, 2 cycle].
class Source final : public Component {
 public:
  Source() { declareOutput(out_, "out", "commands", PortOptions::commandOutput()); }
  UpdateCode update(const CycleInfo& c) noexcept override {
    out_.sample().dof(2);
    out_.sample().tau()[0] = static_cast<double>(c.cycle);
    out_.sample().tau()[1] = 2.0 * static_cast<double>(c.cycle);
    return out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Output<msg::JointTorqueCommand> out_;
};

// Records the commands it receives.
class Sink final : public Component {
 public:
  Sink() {
    declareInput(in_, "in", "commands");
    declareParameter(expect_, "expect", 10, "finish after this many", Range<int>::atLeast(1));
  }
  void onConfigure() override {
    cycles.reserve(static_cast<std::size_t>(*expect_));
    tau.reserve(static_cast<std::size_t>(*expect_));
  }
  UpdateCode update(const CycleInfo& c) noexcept override {
    if (cycles.size() < cycles.capacity()) {
      cycles.push_back(c.cycle);
      tau.push_back(in_->tau()[1]);
      stamp_matches = stamp_matches && in_.cycle() == c.cycle;
    }
    return cycles.size() >= static_cast<std::size_t>(*expect_) ? UpdateCode::kFinished : UpdateCode::kOk;
  }
  std::vector<std::uint64_t> cycles;
  std::vector<double> tau;
  bool stamp_matches = true;

 private:
  Input<msg::JointTorqueCommand> in_;
  Parameter<int> expect_;
};

// Throws from the hook it is told to.
class Thrower final : public Component {
 public:
  Thrower() {
    declareOutput(out_, "out", "never written");
    declareParameter(where_, "where", "configure", {"configure", "activate"}, "the hook that throws");
  }
  void onConfigure() override {
    if (where_.index() == 0) throw std::runtime_error("the URDF cannot be read");
  }
  void onActivate() override {
    if (where_.index() == 1) throw std::runtime_error("no initial state");
  }
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kOk; }

 private:
  Output<msg::JointState> out_;
  EnumParameter where_;
};

inline void registerTestComponents(ComponentRegistry& r) {
  // Their ports use the robot application's types (the robot plugin registers them the same way).
  singularis::robot_msgs::addTopicTypes(r);
  r.add<Plant>("test_plant", "lockstep toy plant");
  r.add<Reference>("test_reference", "constant reference");
  r.add<Controller>("test_controller", "P controller on two inputs");
  r.add<Sink>("test_sink", "records commands");
  r.add<Watch>("test_watch", "records the cycles of a state and a reference");
  r.add<Source>("test_source", "periodic commands");
  r.add<Thrower>("test_thrower", "throws in a hook");
}

}  // namespace fwtest
