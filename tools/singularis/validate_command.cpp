// singularis validate: checks a deployment file as a whole before anything starts.
#include "args.hpp"
#include "commands.hpp"

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"

#include <iostream>

namespace singularis::cli {

int runValidateCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("validate"));
  if (args.positional().size() != 1) throw UsageError("expected one deployment file: singularis validate FILE.xml");
  framework::ValidateOptions options;
  if (args.has("domain")) {
    options.domain = parseDomain(args.get("domain"));
  }
  framework::ComponentRegistry registry;
  const std::string& path = args.positional().front();
  const framework::ValidationResult result = framework::validateDeployment(path, registry, options);
  if (!result.ok()) {
    std::cerr << result.diagnostics.format();
    return kUsageExit;
  }
  std::size_t components = 0;
  for (const auto& p : result.deployment.processes) components += p.components.size();
  std::cout << path << ": ok (" << result.deployment.processes.size() << " process"
            << (result.deployment.processes.size() == 1 ? "" : "es") << ", " << components << " components)\n";
  return 0;
}

}  // namespace singularis::cli
