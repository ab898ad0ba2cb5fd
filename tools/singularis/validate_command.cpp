// singularis validate: checks a deployment file as a whole before anything starts. Of the plugins
// it names, only those of the installation are loaded (their components' own checks run); any
// other is checked from its manifest and none of its code runs (registry.hpp).
#include "args.hpp"
#include "recording.hpp"
#include "commands.hpp"

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"

#include <iostream>

namespace singularis::cli {

int runValidateCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("validate"));
  if (args.positional().size() != 1) throw UsageError("expected one deployment file: singularis validate FILE.xml");
  framework::ValidateOptions options;
  options.domain = domainOption(args);
  // Nothing of a plugin outside the installation runs: it is checked from its manifest.
  options.plugin_code = args.has("manifests-only") ? framework::ValidateOptions::PluginCode::kNone
                                                    : framework::ValidateOptions::PluginCode::kInstalled;
  framework::ComponentRegistry registry;
  const std::string path = deploymentFile(args.positional().front());  // a file, or a shipped deployment's name
  const framework::ValidationResult result = framework::validateDeployment(path, registry, options);
  if (!result.ok()) {
    std::cerr << result.diagnostics.format();
    return kUsageExit;
  }
  std::size_t components = 0;
  for (const auto& p : result.deployment.processes) components += p.components.size();
  std::cout << path << ": ok (" << result.deployment.processes.size() << " process"
            << (result.deployment.processes.size() == 1 ? "" : "es") << ", " << components << " components)\n";
  for (const framework::PluginSpec& p : result.deployment.plugins)
    if (p.described)
      std::cout << "  plugin '" << p.path << "': described by its manifest, not loaded ("
                << (args.has("manifests-only") ? "--manifests-only" : "it lies outside the installation")
                << "): its components' own parameter checks run when it is deployed\n";
  return 0;
}

}  // namespace singularis::cli
