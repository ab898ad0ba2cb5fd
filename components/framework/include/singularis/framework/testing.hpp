// Running one component without DDS, for its unit tests: set parameters from text as a deployment
// would, drive the lifecycle, push input samples, run update() for a cycle and read back what it
// wrote (each written sample goes through the type's real CDR serialisation).
//
//   ComponentHarness h(registry, "kinematics");
//   h.set("urdf", "deploy/robots/puma560.urdf");
//   h.configure();
//   h.activate();
//   msg::JointState s;  s.stamp().cycle(7);  ...
//   h.push("state", s);
//   EXPECT_EQ(h.update(7, 0.007), UpdateCode::kOk);
//   const auto& out = h.written<msg::ModelState>("model");
#pragma once

#include "singularis/framework/registry.hpp"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace singularis::framework {

class ComponentHarness {
 public:
  // The component of a registered type, named `name` (its context's name).
  ComponentHarness(const ComponentRegistry& registry, const std::string& type, const std::string& name = "under_test");
  explicit ComponentHarness(std::unique_ptr<Component> component, const std::string& name = "under_test");
  ~ComponentHarness();
  ComponentHarness(const ComponentHarness&) = delete;
  ComponentHarness& operator=(const ComponentHarness&) = delete;

  Component& component() { return *component_; }
  // The context the component sees (time mode, period, base directory...): change before configure().
  ComponentContext& context();

  // Sets a parameter from text; throws std::invalid_argument with the reason.
  void set(const std::string& parameter, const std::string& value);
  // Lifecycle hooks, as the runtime calls them (exceptions propagate).
  void configure();
  void activate();
  void deactivate();
  void cleanup();

  // Delivers a sample to an input as if it had been received; throws std::invalid_argument for an
  // unknown input or a sample of another type.
  template <class T>
  void push(const std::string& input, const T& sample) {
    *static_cast<T*>(slotFor(input, TopicTraits<T>::type())) = sample;
    commit(input);
  }
  // Runs update() for a cycle: each input presents its sample stamped `cycle` if it holds one,
  // else its newest (as the runtime does for trigger and other inputs).
  UpdateCode update(std::uint64_t cycle, double time);

  // Every sample the component wrote on an output so far, deserialised; throws
  // std::invalid_argument for an unknown output or another type.
  template <class T>
  std::vector<T> written(const std::string& output) const {
    std::vector<T> v;
    const std::size_t n = writtenCount(output, TopicTraits<T>::type());
    v.resize(n);
    for (std::size_t i = 0; i < n; ++i) readWritten(output, i, &v[i]);
    return v;
  }
  void clearWritten();

 private:
  struct Capture;
  void init(const std::string& name);
  void* slotFor(const std::string& input, const TopicType& type);
  void commit(const std::string& input);
  std::size_t writtenCount(const std::string& output, const TopicType& type) const;
  void readWritten(const std::string& output, std::size_t index, void* out) const;

  std::unique_ptr<Component> component_;
  std::vector<std::unique_ptr<Capture>> captures_;
};

}  // namespace singularis::framework
