// singularis describe: every registered component type with its ports and parameters, read from
// the plugins' manifests (ComponentRegistry::describePlugin): no plugin is loaded, nothing of one
// runs.
//
//   singularis describe [--plugin LIB]... [--json|--markdown] [TYPE]
//
// Every type, or only TYPE, of the --plugin libraries, or with none of every component library
// installed (ComponentRegistry::installedPlugins(): SINGULARIS_PLUGIN_PATH, <lib>/singularis/plugins
// and the framework library's directory). Text by default; --json one document; --markdown the tables that
// components/robot/README.md carries between its generated-table markers
// (tools/gen_component_tables.py writes them; ctest introspect.component_tables compares them).
#include "args.hpp"
#include "commands.hpp"
#include "plugins.hpp"

#include "singularis/framework/registry.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace singularis::cli {
namespace {

using framework::Component;
using framework::ComponentRegistry;
using framework::ParameterBase;
using framework::PortBase;
using framework::PortDirection;

std::string portNote(const PortBase& p) {
  if (p.direction() == PortDirection::kInput) return p.options().optional ? "optional" : "required";
  return p.options().command ? "command path" : "";
}

std::string parameterNote(const ParameterBase& p) {
  std::string s;
  if (p.deploymentWide()) s = "deployment-wide";
  if (p.role() != framework::ParameterRole::kNone)
    s += (s.empty() ? "" : ", ") + std::string("role: ") + framework::toString(p.role());
  return s;
}

std::string libraryName(const ComponentRegistry::Entry& e) {
  return e.library.empty() ? "(built in)" : std::filesystem::path(e.library).filename().string();
}

nlohmann::json describeJson(const ComponentRegistry& registry, const std::vector<std::string>& names) {
  nlohmann::json types = nlohmann::json::array();
  for (const std::string& name : names) {
    const ComponentRegistry::Entry& e = *registry.find(name);
    const std::unique_ptr<Component> c = e.make();
    nlohmann::json ports = nlohmann::json::array(), params = nlohmann::json::array();
    for (const PortBase* p : c->ports())
      ports.push_back({{"name", p->name()},
                       {"direction", framework::toString(p->direction())},
                       {"type", p->type().name},
                       {"dds_type", p->type().dds_name},
                       {"required", p->direction() == PortDirection::kInput && !p->options().optional},
                       {"command", p->options().command},
                       {"description", p->description()}});
    for (const ParameterBase* p : c->parameters()) {
      nlohmann::json j = {{"name", p->name()},
                          {"type", framework::toString(p->kind())},
                          {"required", p->required()},
                          {"default", p->required() ? nlohmann::json() : nlohmann::json(p->defaultText())},
                          {"range", p->constraintText()},
                          {"deployment_wide", p->deploymentWide()},
                          {"role", framework::toString(p->role())},
                          {"description", p->description()}};
      if (!p->choices().empty()) j["choices"] = p->choices();
      params.push_back(j);
    }
    types.push_back({{"type", name},
                     {"description", e.description},
                     {"library", libraryName(e)},
                     {"ports", ports},
                     {"parameters", params}});
  }
  return {{"component_types", types}};
}

// A Markdown table cell: '|' escaped, newlines folded.
std::string cell(std::string s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|')
      out += "\\|";
    else if (ch == '\n')
      out += ' ';
    else
      out += ch;
  }
  return out;
}

std::string code(const std::string& s) { return s.empty() ? "" : "`" + s + "`"; }

void printMarkdown(const nlohmann::json& doc, std::ostream& out) {
  bool first = true;
  for (const auto& t : doc["component_types"]) {
    if (!first) out << "\n";
    first = false;
    out << "#### `" << t["type"].get<std::string>() << "` (" << t["library"].get<std::string>() << ")\n\n"
        << cell(t["description"]) << "\n\n"
        << "| port | direction | type | | description |\n|---|---|---|---|---|\n";
    for (const auto& p : t["ports"]) {
      const std::string note = p["direction"] == "input" ? (p["required"] ? "required" : "optional")
                                                           : (p["command"] ? "command path" : "");
      out << "| `" << p["name"].get<std::string>() << "` | " << p["direction"].get<std::string>() << " | "
          << p["type"].get<std::string>() << " | " << note << " | " << cell(p["description"]) << " |\n";
    }
    out << "\n| parameter | type | default | accepted | description |\n|---|---|---|---|---|\n";
    for (const auto& p : t["parameters"]) {
      std::string def = p["required"] ? "required" : code(cell(p["default"]));
      if (!p["required"] && p["default"].get<std::string>().empty()) def = "\"\"";
      std::string desc = cell(p["description"]);
      std::string note;
      if (p["deployment_wide"] && desc.find("deployment-wide") == std::string::npos) note = "deployment-wide";
      if (p["role"] != "none") note += (note.empty() ? "" : ", ") + std::string("role: ") + p["role"].get<std::string>();
      if (!note.empty()) desc += " (" + note + ")";
      out << "| `" << p["name"].get<std::string>() << "` | " << p["type"].get<std::string>() << " | " << def << " | "
          << cell(p["range"]) << " | " << desc << " |\n";
    }
  }
}

void printText(const ComponentRegistry& registry, const std::vector<std::string>& names, std::ostream& out) {
  for (const std::string& name : names) {
    const ComponentRegistry::Entry& e = *registry.find(name);
    const std::unique_ptr<Component> c = e.make();
    out << name << " (" << libraryName(e) << "): " << e.description << "\n  ports:\n";
    for (const PortBase* p : c->ports())
      out << "    " << p->name() << "  " << framework::toString(p->direction()) << "  " << p->type().name
          << (portNote(*p).empty() ? "" : "  " + portNote(*p)) << "  - " << p->description() << "\n";
    out << "  parameters:\n";
    for (const ParameterBase* p : c->parameters()) {
      out << "    " << p->name() << "  " << framework::toString(p->kind()) << "  "
          << (p->required() ? std::string("required") : "default '" + p->defaultText() + "'") << "  "
          << p->constraintText() << (parameterNote(*p).empty() ? "" : "  " + parameterNote(*p)) << "  - "
          << p->description() << "\n";
    }
  }
}

}  // namespace

int runDescribeCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("describe"));
  if (args.positional().size() > 1)
    throw UsageError("unexpected argument '" + args.positional()[1] +
                     "': singularis describe [--plugin LIB]... [--json|--markdown] [TYPE]");
  if (args.has("json") && args.has("markdown")) throw UsageError("give --json or --markdown, not both");
  ComponentRegistry registry;
  if (args.has("plugin")) {
    describePlugins(registry, args.getAll("plugin"));
  } else {
    // Every component library installed: the plugin directories' files with the Singularis note
    // (read as files; a library of another ABI version or without the note is skipped), each
    // described by its manifest.
    for (const std::string& path : ComponentRegistry::installedPlugins()) {
      try {
        registry.describePlugin(path);
      } catch (const framework::PluginError& e) {
        std::cerr << "singularis describe: warning: " << e.what() << "\n";
      }
    }
  }
  if (registry.typeNames().empty()) {
    std::string dirs;
    for (const std::string& d : ComponentRegistry::pluginDirectories()) dirs += (dirs.empty() ? "" : ", ") + d;
    std::cerr << "singularis describe: no component type registered (no plugin found in " << dirs
              << "; name a component library: --plugin LIB)\n";
  }
  std::vector<std::string> names = registry.typeNames();
  if (!args.positional().empty()) {
    const std::string& type = args.positional().front();
    if (registry.find(type) == nullptr) {
      std::string valid;
      for (const std::string& n : names) valid += (valid.empty() ? "" : ", ") + n;
      throw UsageError("no component type '" + type + "' is registered (registered: " +
                       (valid.empty() ? "none; name a component library: --plugin LIB" : valid) + ")");
    }
    names = {type};
  }
  if (args.has("json"))
    std::cout << describeJson(registry, names).dump(2) << "\n";
  else if (args.has("markdown"))
    printMarkdown(describeJson(registry, names), std::cout);
  else
    printText(registry, names, std::cout);
  return 0;
}

}  // namespace singularis::cli
