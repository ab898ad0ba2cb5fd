// singularis security init FILE.xml --keystore DIR [--force] [--days N]: makes the keystore of a
// secure deployment (a CA, one identity per process and per tool, the governance and the
// permissions derived from the deployment, all signed). Running it again on a keystore that
// matches changes nothing; one that does not match is refused without --force.
//
// singularis security check FILE.xml [--keystore DIR]: checks every identity of the keystore
// against the deployment, as a deployment's processes and tools check theirs at start.
#include "args.hpp"
#include "recording.hpp"
#include "commands.hpp"

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/security.hpp"
#include "singularis/framework/sha256.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>

namespace singularis::cli {

namespace {

constexpr const char* kUsage =
    "singularis security init FILE.xml [--keystore DIR] [--force] [--days N] | security check FILE.xml [--keystore DIR] "
    "| security sign-plugins FILE.xml [--keystore DIR]";

// The deployment, or nothing when it is not valid (its problems are printed, one line each).
std::optional<framework::Deployment> readDeployment(const std::string& path, framework::ComponentRegistry& registry) {
  framework::ValidateOptions o;
  o.plugin_code = framework::ValidateOptions::PluginCode::kNone;  // the keystore needs the graph, no plugin code
  const framework::ValidationResult v = framework::validateDeployment(path, registry, o);
  if (!v.ok()) {
    std::cerr << v.diagnostics.format();
    return std::nullopt;
  }
  return v.deployment;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw framework::SecurityError(path + ": cannot be read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// --keystore, else the deployment's <security keystore>.
std::string keystoreOf(const Args& args, const framework::Deployment& d) {
  if (args.has("keystore")) return std::filesystem::absolute(args.get("keystore")).lexically_normal().string();
  if (!d.security.enabled)
    throw UsageError(d.file + ": the deployment has no <security keystore=\"DIR\"/>: give --keystore DIR");
  return d.security.path;
}

}  // namespace

int runSecurityCommand(int argc, char** argv) {
  if (argc < 3) throw UsageError(std::string("expected a sub-command: ") + kUsage);
  const std::string sub = argv[2];
  if (sub != "init" && sub != "check" && sub != "sign-plugins")
    throw UsageError("unknown sub-command '" + sub + "': " + kUsage);
  const Args args(argc, argv, 3, verbSpec("security"));
  if (args.positional().size() != 1) throw UsageError(std::string("expected one deployment file: ") + kUsage);
  framework::ComponentRegistry registry;
  const std::optional<framework::Deployment> valid = readDeployment(deploymentFile(args.positional().front()), registry);
  if (!valid) return kUsageExit;
  const framework::Deployment& d = *valid;
  const std::string dir = keystoreOf(args, d);
  try {
    const std::vector<std::string> plugins = framework::deploymentPlugins(d);
    if (sub == "check") {
      for (const framework::SecurityGrant& g : framework::securityGrants(d))
        framework::checkKeystore(dir, g.identity, &d);
      // Each plugin the deployment may load: signed by the CA, for the bytes it has now.
      for (const std::string& lib : plugins) {
        const std::string digest = framework::signedPluginDigest(dir, lib);
        const std::string actual = framework::sha256Hex(readBytes(lib));
        if (digest != actual)
          throw framework::SecurityError(framework::pluginSignaturePath(dir, lib) + ": signs the manifest of " + lib +
                                         " with SHA-256 " + digest + ", the file has " + actual +
                                         " (sign it again: singularis security sign-plugins " + d.file + ")");
      }
      std::cout << dir << ": ok for deployment '" << d.name << "' (" << framework::securityGrants(d).size()
                << " identities, " << plugins.size() << " plugins signed)\n";
      return 0;
    }
    if (sub == "sign-plugins") {
      const std::vector<std::string> written = framework::signPluginManifests(dir, plugins);
      std::cout << dir << ": signed the manifests of " << written.size() << " plugin" << (written.size() == 1 ? "" : "s")
                << " (deployment '" << d.name << "')\n";
      for (const std::string& lib : plugins) std::cout << "  " << lib << "\n";
      return 0;
    }
    framework::KeystoreInitOptions o;
    o.force = args.has("force");
    if (args.has("days")) {
      o.days = static_cast<int>(parseInteger(args.get("days"), "days", 1, 36500, "days"));
    }
    const framework::KeystoreInitResult r = framework::initKeystore(d, dir, o);
    const char* what = r == framework::KeystoreInitResult::kUpToDate ? "up to date, nothing changed"
                       : r == framework::KeystoreInitResult::kRemade  ? "remade"
                                                                      : "created";
    std::cout << dir << ": " << what << " (deployment '" << d.name << "', " << framework::securityGrants(d).size()
              << " identities" << (r == framework::KeystoreInitResult::kUpToDate ? "" : ", " + std::to_string(plugins.size()) + " plugins signed") << ")\n";
    return 0;
  } catch (const framework::SecurityError& e) {
    std::cerr << "singularis security " << sub << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace singularis::cli
