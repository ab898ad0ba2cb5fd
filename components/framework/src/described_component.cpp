#include "described_component.hpp"

#include "access.hpp"
#include "singularis/framework/data_paths.hpp"

#include <cstdlib>
#include <stdexcept>

namespace singularis::framework::detail {
namespace {

class DescribedInput final : public InputBase {
  void* slotData(std::size_t) noexcept override { return nullptr; }
  void allocate(std::size_t) override { throw std::logic_error("a described port cannot be bound"); }
};

class DescribedOutput final : public OutputBase {};

template <class T>
Range<T> rangeOf(const ManifestParameter& p) {
  Range<T> r;
  if (p.min) r.min = static_cast<T>(*p.min);
  if (p.max) r.max = static_cast<T>(*p.max);
  r.min_exclusive = p.min_exclusive;
  r.max_exclusive = p.max_exclusive;
  return r;
}

std::string defaultText(const ManifestParameter& p) {
  if (!p.default_in_data) return p.default_text;
  const std::string data = installedDataDirectory();
  return data.empty() ? p.default_text : data + "/" + p.default_text;
}

}  // namespace

DescribedComponent::DescribedComponent(const ManifestComponent& m, const std::vector<const TopicType*>& port_types,
                                       std::string library)
    : library_(std::move(library)) {
  for (std::size_t i = 0; i < m.ports.size(); ++i) {
    const ManifestPort& p = m.ports[i];
    std::unique_ptr<PortBase> port;
    if (p.direction == PortDirection::kInput)
      port = std::make_unique<DescribedInput>();
    else
      port = std::make_unique<DescribedOutput>();
    ComponentAccess::addPort(*this, *port, p.name, p.description, p.direction, *port_types[i], p.options);
    owned_ports_.push_back(std::move(port));
  }
  for (const ManifestParameter& p : m.parameters) {
    // (the manifest reader has checked that each default parses as its kind and lies in its range)
    switch (p.kind) {
      case ParameterKind::kDouble: {
        auto q = std::make_unique<Parameter<double>>();
        if (p.required)
          declareRequiredParameter(*q, p.name, p.description, rangeOf<double>(p));
        else
          declareParameter(*q, p.name, std::strtod(p.default_text.c_str(), nullptr), p.description, rangeOf<double>(p));
        owned_parameters_.push_back(std::move(q));
        break;
      }
      case ParameterKind::kInt: {
        auto q = std::make_unique<Parameter<int>>();
        if (p.required)
          declareRequiredParameter(*q, p.name, p.description, rangeOf<int>(p));
        else
          declareParameter(*q, p.name, static_cast<int>(std::strtol(p.default_text.c_str(), nullptr, 10)), p.description,
                           rangeOf<int>(p));
        owned_parameters_.push_back(std::move(q));
        break;
      }
      case ParameterKind::kBool: {
        auto q = std::make_unique<Parameter<bool>>();
        if (p.required)
          declareRequiredParameter(*q, p.name, p.description);
        else
          declareParameter(*q, p.name, p.default_text == "true", p.description);
        owned_parameters_.push_back(std::move(q));
        break;
      }
      case ParameterKind::kString: {
        auto q = std::make_unique<Parameter<std::string>>();
        if (p.required)
          declareRequiredParameter(*q, p.name, p.description);
        else if (p.role != ParameterRole::kNone)
          declareParameter(*q, p.name, defaultText(p), p.description, p.role);
        else
          declareParameter(*q, p.name, defaultText(p), p.description);
        owned_parameters_.push_back(std::move(q));
        break;
      }
      case ParameterKind::kEnum: {
        auto q = std::make_unique<EnumParameter>();
        declareParameter(*q, p.name, p.default_text, p.choices, p.description);
        owned_parameters_.push_back(std::move(q));
        break;
      }
    }
    if (p.deployment_wide) declareDeploymentWide(*owned_parameters_.back());
  }
  for (const CounterSpec& c : m.counters) declareCounter(c.name, c.description);
}

void DescribedComponent::onConfigure() {
  throw std::runtime_error("component type '" + context().type + "' of plugin '" + library_ +
                           "' was described from its manifest, not loaded: it cannot run");
}

}  // namespace singularis::framework::detail
