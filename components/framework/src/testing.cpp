#include "singularis/framework/testing.hpp"

#include "access.hpp"

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace singularis::framework {

using detail::ComponentAccess;
using detail::PortAccess;

// Serialises every sample written on one output.
struct ComponentHarness::Capture final : detail::WriterHandle {
  explicit Capture(OutputBase& p) : port(&p), support(p.type().make_support()) {}
  bool write(void* sample) noexcept override {
    try {
      eprosima::fastrtps::rtps::SerializedPayload_t payload(support->getSerializedSizeProvider(sample)());
      if (!support->serialize(sample, &payload)) return false;
      samples.emplace_back(reinterpret_cast<const char*>(payload.data),
                           reinterpret_cast<const char*>(payload.data) + payload.length);
      return true;
    } catch (...) {
      return false;
    }
  }
  OutputBase* port;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support;
  std::vector<std::vector<char>> samples;
};

ComponentHarness::ComponentHarness(const ComponentRegistry& registry, const std::string& type,
                                   const std::string& name) {
  const ComponentRegistry::Entry* e = registry.find(type);
  if (e == nullptr) throw std::invalid_argument("unknown component type '" + type + "'");
  component_ = e->make();
  ComponentAccess::context(*component_).type = type;
  init(name);
}

ComponentHarness::ComponentHarness(std::unique_ptr<Component> component, const std::string& name)
    : component_(std::move(component)) {
  if (!component_) throw std::invalid_argument("no component");
  init(name);
}

ComponentHarness::~ComponentHarness() {
  for (auto& c : captures_) PortAccess::setWriter(*c->port, nullptr);
}

void ComponentHarness::init(const std::string& name) {
  ComponentAccess::context(*component_).name = name;
  for (PortBase* p : component_->ports()) {
    PortAccess::bind(*p, p->name());
    if (p->direction() == PortDirection::kInput) {
      PortAccess::allocate(*static_cast<InputBase*>(p));
    } else {
      auto c = std::make_unique<Capture>(*static_cast<OutputBase*>(p));
      PortAccess::setWriter(*static_cast<OutputBase*>(p), c.get());
      captures_.push_back(std::move(c));
    }
  }
}

ComponentContext& ComponentHarness::context() { return ComponentAccess::context(*component_); }

void ComponentHarness::set(const std::string& parameter, const std::string& value) {
  ParameterBase* p = component_->findParameter(parameter);
  if (p == nullptr) throw std::invalid_argument("unknown parameter '" + parameter + "'");
  std::string why;
  if (!p->set(value, why)) throw std::invalid_argument("parameter '" + parameter + "': " + why);
}

void ComponentHarness::configure() {
  component_->checkParameters();
  component_->onConfigure();
}
void ComponentHarness::activate() { component_->onActivate(); }
void ComponentHarness::deactivate() { component_->onDeactivate(); }
void ComponentHarness::cleanup() { component_->onCleanup(); }

void* ComponentHarness::slotFor(const std::string& input, const TopicType& type) {
  PortBase* p = component_->findPort(input);
  if (p == nullptr || p->direction() != PortDirection::kInput) throw std::invalid_argument("no input '" + input + "'");
  if (&p->type() != &type)
    throw std::invalid_argument("input '" + input + "' takes " + p->type().name + ", not " + type.name);
  return PortAccess::nextSlot(*static_cast<InputBase*>(p));
}

void ComponentHarness::commit(const std::string& input) {
  PortAccess::commit(*static_cast<InputBase*>(component_->findPort(input)), 0);
}

UpdateCode ComponentHarness::update(std::uint64_t cycle, double time) {
  std::vector<InputBase*> inputs;
  for (PortBase* p : component_->ports()) {
    if (p->direction() != PortDirection::kInput) continue;
    auto* in = static_cast<InputBase*>(p);
    if (!PortAccess::selectCycle(*in, cycle)) PortAccess::selectNewest(*in);
    inputs.push_back(in);
  }
  const CycleInfo info{cycle, time, 0};
  ComponentAccess::setCycle(*component_, info);
  const UpdateCode code = component_->update(info);
  for (InputBase* in : inputs) PortAccess::consumed(*in);
  return code;
}

std::size_t ComponentHarness::writtenCount(const std::string& output, const TopicType& type) const {
  for (const auto& c : captures_) {
    if (c->port->name() != output) continue;
    if (&c->port->type() != &type)
      throw std::invalid_argument("output '" + output + "' writes " + c->port->type().name + ", not " + type.name);
    return c->samples.size();
  }
  throw std::invalid_argument("no output '" + output + "'");
}

void ComponentHarness::readWritten(const std::string& output, std::size_t index, void* out) const {
  for (const auto& c : captures_) {
    if (c->port->name() != output) continue;
    const std::vector<char>& bytes = c->samples[index];
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
    std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(payload.data));
    payload.length = static_cast<std::uint32_t>(bytes.size());
    if (!c->support->deserialize(&payload, out))
      throw std::runtime_error("output '" + output + "': a sample does not deserialise");
    return;
  }
}

void ComponentHarness::clearWritten() {
  for (auto& c : captures_) c->samples.clear();
}

}  // namespace singularis::framework
