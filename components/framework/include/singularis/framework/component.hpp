// The component API: what a Singularis component is and how it declares itself.
//
// A component is a thin adapter over a pure library: read its input ports, call the library, write
// its output ports. It declares everything the framework and the deployment checker need in ONE
// place, its constructor:
//
//   class Gain final : public Component {
//    public:
//     Gain() {
//       declareInput(in_, "in", "joint state to scale");
//       declareOutput(out_, "out", "scaled torque");
//       declareParameter(gain_, "gain", 2.0, "scale factor, N m per rad", Range<double>::between(-10, 10));
//     }
//     UpdateCode update(const CycleInfo&) noexcept override { ...; out_.write(); return UpdateCode::kOk; }
//    private:
//     Input<msg::JointState> in_;
//     Output<msg::JointTorqueCommand> out_;
//     Parameter<double> gain_;
//   };
//
// The constructor only declares (the validator constructs components to read their declarations,
// then discards them); work that can fail goes in onConfigure().
//
// Lifecycle (driven by the runtime; the hooks run in the component's own thread or before it
// starts, never concurrently with update(); a switch's onActivate(): below):
//
//   Unconfigured --onConfigure--> Inactive --onActivate--> Active --onDeactivate--> Inactive
//   Inactive --onCleanup--> Unconfigured
//   Active: update() once per trigger; kFinished --> Finished (no more updates)
//   a hook that throws, or update() returning kError --> Error (onError() is called)
//
// A component may stay Inactive for a whole run (a controller loaded for a later switch): its
// inputs are still received, so it can start bumplessly from the live state. When a switch
// activates a member of a switch group, onActivate() runs first off the real-time threads (it may
// throw: the switch is then refused and nothing changes) while the component's own thread is
// still taking its inputs, so onActivate() must not read them (prepare, reset); then
// onTakeOver() runs in the component's thread right before its first update() at the switch
// cycle, with that cycle's inputs selected: read the live state there.
//
// Hooks may throw (the runtime reports the message with the component's name and moves it to
// Error). update() is noexcept and must follow the real-time discipline: no allocation, no lock,
// no blocking call, no unthrottled printing; it reports trouble through its return code.
#pragma once

#include "singularis/framework/parameter.hpp"
#include "singularis/framework/port.hpp"

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace singularis::framework {

enum class UpdateCode {
  kOk,        // outputs written as usual
  kSkipped,   // nothing to do this cycle (no output written)
  kError,     // the component cannot go on: it moves to Error
  kFinished,  // the component has done its job (end of a scenario): no more updates
};
const char* toString(UpdateCode code);

enum class LifecycleState { kUnconfigured, kInactive, kActive, kFinished, kError };
const char* toString(LifecycleState state);  // "unconfigured", "inactive", "active", "finished", "error"

// How the deployment's clock runs (see the deployment XML's time_mode).
enum class TimeMode {
  kLockstep,  // simulated time; the plant steps when the command of the cycle has arrived
  kRealtime,  // wall-clock time with absolute deadlines
};
const char* toString(TimeMode mode);  // "lockstep", "realtime"

// The limits of the deployment's safety monitor (<safety> of the deployment file; the defaults
// are the schema's). The framework only carries them: a component that drives actuators (the
// robot's plant, docs/plant.md) applies them. Times in s.
struct SafetyLimits {
  enum class Monitor { kOn, kReport, kOff };
  Monitor monitor = Monitor::kOn;  // kReport: say what it finds, act on nothing
  double saturation_time = 1.0;    // a joint saturated in more than `share` of this window ...
  double share = 0.5;
  double torque_ratio = 10.0;      // ... or commanded beyond this multiple of its effort limit ...
  double torque_time = 0.2;        // ... in more than `share` of this window
  double tracking_error = 0.2;     // m: the controlled point this far from its reference ...
  double tracking_time = 0.05;     // ... for longer than this
  double hold_time = 0.5;          // then the arm is held this long and the run ends with an error
};
const char* toString(SafetyLimits::Monitor m);  // "on", "report", "off"

// What the deployment tells a component about its place in it (set before onConfigure()).
struct ComponentContext {
  std::string name;     // instance name, unique in the deployment
  std::string type;     // component type name
  std::string process;  // process name
  TimeMode time_mode = TimeMode::kLockstep;
  double period = 0.0;   // trigger period, s; 0 for a data trigger
  std::string base_dir;  // directory of the deployment file
  SafetyLimits safety;   // the deployment's <safety>
  // `path` if absolute, else relative to base_dir, or, when it is not there, to the installation's
  // deploy directory (data_paths.hpp: a copy of a shipped deployment made elsewhere), for file
  // parameters such as a URDF or a scenario.
  std::string resolvePath(const std::string& path) const;
};

namespace detail {
struct ComponentAccess;
template <class T>
struct Identity {
  using type = T;
};
}  // namespace detail

// A counter a component reports at the end of a run (counters()), declared in its constructor so
// that the validator can check a <budget> on it before anything runs.
struct CounterSpec {
  std::string name, description;
};

class Component {
 public:
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  // Lifecycle hooks. They may throw; see the header comment.
  virtual void onConfigure() {}
  virtual void onActivate() {}
  virtual void onDeactivate() {}
  virtual void onCleanup() {}
  virtual void onError() noexcept {}
  // A switch made this component the active member of its switch group (see runtime.hpp,
  // Runtime::requestSwitch): called by its own thread right before the first update() of the
  // switch cycle, with that cycle's inputs selected, so that it can take over bumplessly from the
  // live inputs (the torque the plant applied last, its filters' state). onActivate() has run
  // before, off the real-time threads, while the outgoing member was still in charge. Real-time:
  // no allocation, no throw.
  virtual void onTakeOver(const CycleInfo& cycle) noexcept { (void)cycle; }

  // Checks the parameter values as a whole, as onConfigure() would use them, without DDS and
  // without keeping anything (parse a text value, load a file a parameter names): what configure
  // would refuse. The validator calls it once the parameters are set and the context is filled
  // (so `singularis validate` refuses what `deploy` would), and the runtime calls it right before
  // onConfigure(), so each check is written once. Throws: a ParameterError names the parameter
  // (the validator points at its <param>), any other std::exception the component.
  virtual void checkParameters() const {}

  // One cycle. Real-time: never throws, never allocates.
  virtual UpdateCode update(const CycleInfo& cycle) noexcept = 0;
  // Why the last update() returned kError, in the component's words ("" or null: it does not say):
  // appended to the runtime's "update() returned an error at cycle N" (the report, the headline).
  // A fixed buffer of the component's, filled in update() (no allocation there).
  virtual const char* errorText() const noexcept { return nullptr; }

  // The component's own counters (name, value) for the end-of-run report, e.g. a plant's late and
  // missing commands. Called only while update() cannot run (after the component's thread stopped).
  // Each is declared in the constructor (declareCounter), or a <budget> on it is refused.
  virtual std::vector<std::pair<std::string, double>> counters() const { return {}; }

  // Declarations, in declaration order.
  const std::vector<PortBase*>& ports() const noexcept { return ports_; }
  const std::vector<ParameterBase*>& parameters() const noexcept { return parameters_; }
  const std::vector<CounterSpec>& declaredCounters() const noexcept { return counters_; }
  PortBase* findPort(std::string_view name) const noexcept;
  ParameterBase* findParameter(std::string_view name) const noexcept;

  const ComponentContext& context() const noexcept { return context_; }
  const std::string& name() const noexcept { return context_.name; }
  // The cycle of the running (or last) update.
  const CycleInfo& currentCycle() const noexcept { return cycle_; }

 protected:
  Component() = default;

  // Ports. A name is an identifier ([A-Za-z_][A-Za-z0-9_]*), unique among the component's ports;
  // a bad or repeated name throws std::logic_error (a programming error, found by any test that
  // constructs the component).
  template <class T>
  void declareInput(Input<T>& port, std::string name, std::string description, PortOptions options = {}) {
    addPort(port, std::move(name), std::move(description), PortDirection::kInput, TopicTraits<T>::type(), options);
  }
  template <class T>
  void declareOutput(Output<T>& port, std::string name, std::string description, PortOptions options = {}) {
    addPort(port, std::move(name), std::move(description), PortDirection::kOutput, TopicTraits<T>::type(), options);
  }

  // Parameters of type double, int, bool or std::string with a default (which must satisfy the
  // range, else std::logic_error), or required (no default: the deployment must set them).
  template <class T>
  void declareParameter(Parameter<T>& p, std::string name, typename detail::Identity<T>::type default_value,
                        std::string description, Range<T> range = {});
  template <class T>
  void declareRequiredParameter(Parameter<T>& p, std::string name, std::string description, Range<T> range = {});
  // A string parameter with a role (ParameterRole) that the tools around a deployment know, e.g.
  //   declareParameter(file_, "file", std::string(), "where the run's result is written", ParameterRole::kResultFile);
  // A component declares each role at most once (else std::logic_error).
  void declareParameter(Parameter<std::string>& p, std::string name, std::string default_value, std::string description,
                        ParameterRole role);
  // An enum parameter: one of `choices`; the default must be one of them.
  void declareParameter(EnumParameter& p, std::string name, std::string default_value, std::vector<std::string> choices,
                        std::string description);
  // Marks a declared parameter as deployment-wide: a setting that describes the whole deployment
  // (the robot's URDF, the scenario) rather than this component. The deployment names it once
  // (<param name= value=> under <deployment>) and the validator gives that value to every
  // component that declares it; a component that sets it itself must agree with the deployment's
  // value and with every other component's, else the deployment is refused.
  void declareDeploymentWide(ParameterBase& p);
  // A counter of counters() (an identifier, declared once, else std::logic_error).
  void declareCounter(std::string name, std::string description);

 private:
  friend struct detail::ComponentAccess;
  void addPort(PortBase& port, std::string name, std::string description, PortDirection direction,
               const TopicType& type, const PortOptions& options);
  void addParameter(ParameterBase& p, std::string name, std::string description, ParameterKind kind, bool required);

  std::vector<PortBase*> ports_;
  std::vector<ParameterBase*> parameters_;
  std::vector<CounterSpec> counters_;
  ComponentContext context_;
  CycleInfo cycle_;
};

// Whether a name is an identifier: [A-Za-z_][A-Za-z0-9_]*.
bool isIdentifier(std::string_view name);

}  // namespace singularis::framework
