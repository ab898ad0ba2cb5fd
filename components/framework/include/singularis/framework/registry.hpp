// Component types by name, and the plugins that provide them.
//
// A component library is a shared object that exports, by name, one registration function:
//
//   #include "singularis/framework/registry.hpp"
//   SINGULARIS_PLUGIN(registry) {
//     registry.add<Gain>("gain", "scales a joint state into a torque");
//   }
//
// The deployment names the library (<plugin library="my_components"/>: libmy_components.so on
// the plugin search path, or a path to the .so). The macro also puts an ELF note in the library
// (plugin_file.hpp), and the build writes the library's manifest beside it (plugin_manifest.hpp:
// its component and topic types, and the SHA-256 of its bytes). A plugin is either
//  * described (describePlugin): its types registered from the manifest, none of its code run,
//    what singularis describe and validate do; or
//  * loaded (loadPlugin): only a library carrying the note of this ABI version and whose bytes
//    have the digest its manifest states is dlopened (its constructors run), then the exported
//    ABI version is checked and the registration function called.
// Nothing registers itself statically, so a type cannot silently vanish at link time: a missing
// library or symbol is an error naming the library and dlerror().
#pragma once

#include "singularis/framework/component.hpp"
#include "singularis/framework/plugin_file.hpp"

#include <deque>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace singularis::framework {

// Bumped when the Component, port or registry layout changes incompatibly.
// 2: Component::onTakeOver; 3: ParameterBase::role(); 4: Component::declareCounter.
inline constexpr int kPluginAbiVersion = 4;

// A plugin that cannot be found or loaded, or a registration conflict; the message names the library.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ComponentRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Component>()>;
  struct Entry {
    std::string type;  // component type name, as in <component type=...>
    std::string description;
    std::string library;  // the plugin that registered it (empty: registered in-process)
    Factory make;
    // From the plugin's manifest (describePlugin): make() gives the declarations only, a
    // component that cannot run.
    bool described = false;
  };

  // Starts with the built-in topic types and no component type.
  ComponentRegistry();
  ~ComponentRegistry();
  ComponentRegistry(const ComponentRegistry&) = delete;
  ComponentRegistry& operator=(const ComponentRegistry&) = delete;

  template <class C>
  void add(std::string type, std::string description) {
    add(std::move(type), std::move(description), [] { return std::unique_ptr<Component>(new C()); });
  }
  // Throws PluginError if the type name is taken (naming both libraries) or not an identifier-like
  // name ([A-Za-z_][A-Za-z0-9_.-]*).
  void add(std::string type, std::string description, Factory make);
  const Entry* find(std::string_view type) const;
  std::vector<std::string> typeNames() const;  // sorted

  // Topic types: the framework's built-in ones and those plugins add (a plugin's registration
  // function adds the types of its ports: registry.addTopicType(TopicTraits<my::Foo>::type())).
  // The registry keeps a pointer: `type` must outlive it (a TopicTraits<T>::type() does, plugins
  // are never unloaded), so that a port's type and the registry's are the same object. Adding
  // the same type again does nothing. Throws PluginError if another type already has the name,
  // or the type has no IDL text or size bound.
  void addTopicType(const TopicType& type);
  // By short name ("JointState") or DDS name ("singularis::msg::JointState").
  const TopicType* findTopicType(std::string_view name) const;
  std::vector<std::string> topicTypeNames() const;
  // Every topic type, built-in first, then in the order added: the catalog of types a recorder
  // can describe.
  std::vector<const TopicType*> topicTypes() const;

  // Loads a plugin library (a path to a .so); loading the same file again does nothing. Nothing
  // of it runs unless, read as files: it carries the Singularis note of this ABI version
  // (readPluginNote), its manifest PATH.manifest.json is well-formed, and the SHA-256 of its
  // bytes is the manifest's (or `sha256` when given: a digest the caller has verified, e.g. from
  // a manifest signed by the deployment's CA). The file is opened once: the note, the digest and
  // dlopen (of /proc/self/fd/N) all read that descriptor, so a file renamed or linked over the
  // path meanwhile is never what runs; a file that its group or others may write is refused (they
  // could rewrite it in place between the digest and the load). Refused unloaded: "plugin 'PATH'
  // not loaded: <reason>" (the note's reason; the manifest's file:line: field; "its bytes are
  // not the ones its manifest describes: ..." naming both digests). Then: "cannot load plugin
  // 'PATH': <dlerror>", a missing registration symbol, an ABI version mismatch, or what the
  // registration function threw. Throws PluginError. `sha256_source` says, in the refusal, where
  // `sha256` comes from ("that the keystore's CA signed (FILE)").
  void loadPlugin(const std::string& path, const std::string& sha256 = "", const std::string& sha256_source = "");
  // Registers the plugin's component and topic types from its manifest, with the same checks of
  // the file as loadPlugin (note, manifest, digest) and without loading it: its entries are
  // `described`, its topic types have no type support (no DDS entity can be made with them).
  // Describing the same file again does nothing. Throws PluginError as loadPlugin does.
  void describePlugin(const std::string& path);
  // Loads the library `path` with its note checked and no manifest: only for the build's own
  // freshly linked output, which singularis-plugin-manifest loads to write the manifest.
  void loadBuildOutput(const std::string& path);
  // The libraries loaded so far, and those described (absolute paths).
  const std::vector<std::string>& plugins() const { return plugins_; }
  const std::vector<std::string>& describedPlugins() const { return described_; }
  // Whether `path` (after realpath) lies directly in the installation's own directories: the
  // framework library's directory or installedPluginDirectory(). Code there is as trusted as the
  // program itself (whoever can write there can replace it), so singularis validate loads such
  // a plugin to run its components' own checks (Component::checkParameters); others it describes.
  static bool isInstalledPlugin(const std::string& path);

  // Where a <plugin library="X"> is: X itself if it contains a '/' (relative to base_dir), else
  // libX.so (or X if it ends in .so) in each of pluginDirectories(search_dirs). Returns the path
  // found, or empty; `tried` gets every candidate.
  static std::string resolvePlugin(const std::string& library, const std::string& base_dir,
                                   const std::vector<std::string>& search_dirs,
                                   std::vector<std::string>* tried = nullptr);
  // The plugin search directories from the environment variable SINGULARIS_PLUGIN_PATH (':'-separated).
  static std::vector<std::string> pluginPathFromEnvironment();
  // Where plugins are looked for by name, in order: `search_dirs`, SINGULARIS_PLUGIN_PATH, the
  // installation's plugin directory (installedPluginDirectory()) and the framework library's own
  // directory (where the shipped plugin is).
  static std::vector<std::string> pluginDirectories(const std::vector<std::string>& search_dirs = {});
  // <lib>/singularis/plugins beside libsingularis_framework.so: where singularis_install_plugin
  // (SingularisPlugin.cmake) installs a plugin built out of tree ("" if the library's directory
  // is unknown).
  static std::string installedPluginDirectory();
  // Every component library in pluginDirectories(): the regular lib*.so files that carry the
  // Singularis note of this ABI version (read as files, never loaded), the first of each file
  // name, in directory order (what singularis describe lists with no --plugin).
  static std::vector<std::string> installedPlugins();

 private:
  // dlsym, ABI check and the all-or-nothing registration of a library dlopened as `handle`.
  void registerLoaded(void* handle, const std::string& path_in, const std::string& path);

  std::vector<Entry> entries_;
  std::vector<const TopicType*> topic_types_;  // built-in, then added
  std::vector<std::string> plugins_, described_;
  std::vector<void*> handles_;  // never closed: components and type information live in them
  std::deque<TopicType> described_types_;  // the manifests' topic types (stable addresses)
  std::string loading_;                    // the library whose registration function is running
};

}  // namespace singularis::framework

#define SINGULARIS_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

// Defines the two symbols a component library exports, its ABI version and its registration
// function, whose body follows the macro; and the library's Singularis note.
#define SINGULARIS_PLUGIN(registry_var)                                                                               \
  SINGULARIS_PLUGIN_NOTE(::singularis::framework::kPluginAbiVersion);                                                 \
  SINGULARIS_PLUGIN_EXPORT int singularis_plugin_abi_version() { return ::singularis::framework::kPluginAbiVersion; } \
  SINGULARIS_PLUGIN_EXPORT void singularis_register_components(::singularis::framework::ComponentRegistry& registry_var)
