// The manifest of a component library: what it registers, written beside it at build time, so
// that a plugin can be described (singularis describe, validate) without running any of its code,
// and loaded only when its bytes are those the manifest was made from.
//
// `<library>.manifest.json` (pluginManifestPath), made by singularis-plugin-manifest right after
// the library is linked (SingularisPlugin.cmake: singularis_plugin_manifest) from the library's
// own registration, loaded once in the build tree; installed beside it by
// singularis_install_plugin with the digest of the installed bytes. Version 1:
//
//   { "singularis_plugin_manifest": 1,
//     "library": "libmy_components.so",          file name when it was made (informative)
//     "sha256": "<64 hex digits>",                of the library's bytes
//     "abi_version": 4,                           kPluginAbiVersion it was built for
//     "component_types": [ { "type", "description",
//         "ports": [ { "name", "direction": "input"|"output", "type": "<DDS type name>",
//                      "description", "optional", "command", "depth", "lossless" } ],
//         "parameters": [ { "name", "kind": "double"|"int"|"bool"|"string"|"enum", "description",
//                           "required", "default" (text, "" when required), "default_in_data"
//                           (the default is a path under the installation's data directory,
//                           written relative to it: installedDataDirectory()), "deployment_wide",
//                           "role": "none"|"result file",
//                           "min", "max", "min_exclusive", "max_exclusive" (double, int: optional),
//                           "choices" (enum) } ],
//         "counters": [ { "name", "description" } ] } ],
//     "topic_types": [ { "name", "dds_name", "registered", "bounded", "sample_size",
//                        "max_serialized_size", "idl" } ] }
//
// topic_types holds every type the library registers ("registered": true) and every other
// non-built-in type its ports use. Every field is required; an unknown field is an error. A
// manifest that is not that is refused with PluginManifestError, one message naming the file,
// the line and the field ("M:12: field 'component_types[0].ports[1].type': expected a string,
// got a number").
#pragma once

#include "singularis/framework/component.hpp"
#include "singularis/framework/registry.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace singularis::framework {

inline constexpr int kPluginManifestFormat = 1;
inline constexpr std::uint64_t kMaxPluginManifestBytes = 4u << 20;

class PluginManifestError : public PluginError {
 public:
  using PluginError::PluginError;
};

struct ManifestPort {
  std::string name, description;
  PortDirection direction = PortDirection::kInput;
  std::string type;  // DDS type name
  PortOptions options;
};

struct ManifestParameter {
  std::string name, description;
  ParameterKind kind = ParameterKind::kString;
  ParameterRole role = ParameterRole::kNone;
  bool required = false;
  bool deployment_wide = false;
  std::string default_text;
  bool default_in_data = false;  // default_text is relative to installedDataDirectory()
  std::optional<double> min, max;  // int parameters: integral values
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;
};

struct ManifestComponent {
  std::string type, description;
  std::vector<ManifestPort> ports;
  std::vector<ManifestParameter> parameters;
  std::vector<CounterSpec> counters;
};

struct ManifestTopicType {
  std::string name, dds_name, idl;
  bool registered = false;
  bool bounded = false;
  std::uint64_t sample_size = 0;
  std::uint32_t max_serialized_size = 0;
};

struct PluginManifest {
  std::string file;  // the manifest's path
  int format = kPluginManifestFormat;
  std::string library;
  std::string sha256;
  int sha256_line = 0;  // where the digest is written (for messages)
  int abi_version = 0;
  std::vector<ManifestComponent> components;
  std::vector<ManifestTopicType> topic_types;
};

// `library` + ".manifest.json".
std::string pluginManifestPath(const std::string& library);

// Parses a manifest's text; `file` names it in messages. Throws PluginManifestError.
PluginManifest parsePluginManifest(const std::string& text, const std::string& file);
// Reads and parses the manifest `file`: a regular file of at most kMaxPluginManifestBytes (a
// missing file, a device, a directory or a larger file is refused before it is read).
PluginManifest readPluginManifest(const std::string& file);

// The manifest of the library `library` (whose bytes have digest `sha256`) as `registry` has it
// after loading that library alone: its component types (each constructed once to read its
// declarations) and its topic types. Throws PluginError if something cannot be described (a
// non-finite range end).
PluginManifest manifestOf(const ComponentRegistry& registry, const std::string& library, const std::string& sha256);

// The manifest as JSON text (what parsePluginManifest reads back to the same manifest).
std::string manifestText(const PluginManifest& manifest);

}  // namespace singularis::framework
