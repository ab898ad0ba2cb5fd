// Changing the parameters of a validated deployment from outside the file, before it runs: by
// role (the component that declares the run's result file, whatever its type) or by name
// (COMPONENT.PARAM=VALUE). Each change is checked as the validator checks a <param>: the component
// and the parameter exist, the value parses and is in range; a bad one throws OverrideError with a
// message naming the file, the component and the parameter, and changes nothing.
#pragma once

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/parameter.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace singularis::framework {

class ComponentRegistry;

class OverrideError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One parameter of one component of a deployment.
struct ParameterRef {
  std::string process, component, type, parameter;
};

// Every parameter declared with `role` by the components of `deployment` (of `process` only, if
// not empty), in file order. Each component type is constructed from `registry` (which
// validateDeployment filled) to read its declarations.
std::vector<ParameterRef> parametersWithRole(const Deployment& deployment, const ComponentRegistry& registry,
                                             ParameterRole role, const std::string& process = "");

struct ParameterOverride {
  std::string component, parameter, value;
};

// "COMPONENT.PARAM=VALUE" (the component name may itself contain dots: the parameter is what
// follows the last dot before '='). Throws OverrideError saying what was expected.
ParameterOverride parseParameterOverride(const std::string& text);

// Sets the parameter (replacing the file's <param> or adding one) after checking it against the
// component's declaration and the component's own check of its parameter set (checkParameters). Throws OverrideError: "FILE: --set plant.gain=x: component 'plant'
// (type) has no parameter 'gain' (its parameters: ...)", "... 'x' is not a number", ...
void applyParameterOverride(Deployment& deployment, const ComponentRegistry& registry, const ParameterOverride& o);

}  // namespace singularis::framework
