// Loading --plugin LIB libraries into a registry, for the verbs that take them (record, describe,
// topic echo).
#pragma once

#include "singularis/framework/registry.hpp"

#include <string>
#include <vector>

namespace singularis::cli {

// Resolves each library (a name found on SINGULARIS_PLUGIN_PATH and beside the framework library,
// or a path to the .so) and loads it. Throws UsageError "--plugin: ..." naming what was tried.
void loadPlugins(framework::ComponentRegistry& registry, const std::vector<std::string>& libraries);
// The same, describing each from its manifest (ComponentRegistry::describePlugin): nothing runs.
void describePlugins(framework::ComponentRegistry& registry, const std::vector<std::string>& libraries);

}  // namespace singularis::cli
