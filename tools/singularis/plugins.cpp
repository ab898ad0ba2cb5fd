#include "plugins.hpp"

#include "args.hpp"

namespace singularis::cli {

namespace {

void addPlugins(framework::ComponentRegistry& registry, const std::vector<std::string>& libraries, bool load) {
  for (const std::string& lib : libraries) {
    std::vector<std::string> tried;
    const std::string path = framework::ComponentRegistry::resolvePlugin(lib, ".", {}, &tried);
    if (path.empty()) {
      std::string looked;
      for (const std::string& t : tried) looked += (looked.empty() ? "" : ", ") + t;
      throw UsageError("--plugin: plugin '" + lib + "' not found; looked for: " + looked);
    }
    try {
      if (load)
        registry.loadPlugin(path);
      else
        registry.describePlugin(path);
    } catch (const framework::PluginError& e) {
      throw UsageError(std::string("--plugin: ") + e.what());
    }
  }
}

}  // namespace

void loadPlugins(framework::ComponentRegistry& registry, const std::vector<std::string>& libraries) {
  addPlugins(registry, libraries, true);
}

void describePlugins(framework::ComponentRegistry& registry, const std::vector<std::string>& libraries) {
  addPlugins(registry, libraries, false);
}

}  // namespace singularis::cli
