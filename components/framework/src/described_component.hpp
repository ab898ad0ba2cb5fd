// A component type as a plugin's manifest describes it: the ports, parameters and counters its
// constructor declares, rebuilt from the manifest, and none of its code. The validator and
// singularis describe read it as they read a constructed component; its parameters parse and
// range-check values as the real ones do (the same Parameter classes). What only code can check
// (Component::checkParameters) is not checked, and it cannot run: configure throws. Internal to
// the framework.
#pragma once

#include "singularis/framework/component.hpp"
#include "singularis/framework/plugin_manifest.hpp"

#include <memory>
#include <string>
#include <vector>

namespace singularis::framework::detail {

class DescribedComponent final : public Component {
 public:
  // `port_types[i]` is the type of `m.ports[i]` (kept by the registry). Throws std::logic_error
  // for a declaration the framework refuses (a default out of its range).
  DescribedComponent(const ManifestComponent& m, const std::vector<const TopicType*>& port_types, std::string library);

  void onConfigure() override;
  UpdateCode update(const CycleInfo&) noexcept override { return UpdateCode::kError; }

 private:
  std::string library_;
  std::vector<std::unique_ptr<PortBase>> owned_ports_;
  std::vector<std::unique_ptr<ParameterBase>> owned_parameters_;
};

}  // namespace singularis::framework::detail
