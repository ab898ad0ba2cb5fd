#include "singularis/framework/registry.hpp"

#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>
#include <unistd.h>

#include "singularis/framework/plugin_file.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <set>

namespace singularis::framework {
namespace {

bool isTypeName(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-')) return false;
  return true;
}

bool isFile(const std::string& path) { return !path.empty() && ::access(path.c_str(), R_OK) == 0; }

std::string absolute(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) != nullptr) return buf;
  return path;
}

std::string frameworkLibraryDir() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&ComponentRegistry::pluginPathFromEnvironment), &info) == 0 ||
      info.dli_fname == nullptr)
    return {};
  const std::string path = absolute(info.dli_fname);
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

}  // namespace

ComponentRegistry::ComponentRegistry() : topic_types_(builtinTopicTypes()) {}

ComponentRegistry::~ComponentRegistry() = default;

void ComponentRegistry::add(std::string type, std::string description, Factory make) {
  if (!isTypeName(type)) throw PluginError("component type name '" + type + "' is not a valid name");
  if (!make) throw PluginError("component type '" + type + "': no factory");
  if (const Entry* e = find(type)) {
    const std::string here = loading_.empty() ? std::string("this program") : "plugin '" + loading_ + "'";
    const std::string there = e->library.empty() ? std::string("this program") : "plugin '" + e->library + "'";
    throw PluginError("component type '" + type + "' registered twice: by " + there + " and by " + here);
  }
  entries_.push_back({std::move(type), std::move(description), loading_, std::move(make)});
}

const ComponentRegistry::Entry* ComponentRegistry::find(std::string_view type) const {
  for (const Entry& e : entries_)
    if (e.type == type) return &e;
  return nullptr;
}

std::vector<std::string> ComponentRegistry::typeNames() const {
  std::vector<std::string> v;
  for (const Entry& e : entries_) v.push_back(e.type);
  std::sort(v.begin(), v.end());
  return v;
}

void ComponentRegistry::addTopicType(const TopicType& type) {
  if (const TopicType* t = findTopicType(type.name)) {
    if (t->dds_name == type.dds_name) return;
    throw PluginError("topic type name '" + type.name + "' is already " + t->dds_name);
  }
  if (const TopicType* t = findTopicType(type.dds_name))
    throw PluginError("topic type " + type.dds_name + " is registered twice: as '" + t->name + "' and as '" +
                      type.name + "'");
  if (type.idl.empty() || type.max_serialized_size == 0 || type.make_support == nullptr)
    throw PluginError("topic type '" + type.name + "' has no IDL text, size bound or type support (make it with "
                      "framework::makeTopicType)");
  topic_types_.push_back(&type);
}

const TopicType* ComponentRegistry::findTopicType(std::string_view name) const {
  for (const TopicType* t : topic_types_)
    if (t->name == name || t->dds_name == name) return t;
  return nullptr;
}

std::vector<std::string> ComponentRegistry::topicTypeNames() const {
  std::vector<std::string> v;
  for (const TopicType* t : topic_types_) v.push_back(t->name);
  return v;
}

std::vector<const TopicType*> ComponentRegistry::topicTypes() const { return topic_types_; }

std::vector<std::string> ComponentRegistry::pluginPathFromEnvironment() {
  std::vector<std::string> dirs;
  const char* env = std::getenv("SINGULARIS_PLUGIN_PATH");
  if (env == nullptr) return dirs;
  std::string s(env);
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t colon = s.find(':', start);
    const std::string dir = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (!dir.empty()) dirs.push_back(dir);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return dirs;
}

std::string ComponentRegistry::resolvePlugin(const std::string& library, const std::string& base_dir,
                                             const std::vector<std::string>& search_dirs,
                                             std::vector<std::string>* tried) {
  auto attempt = [&](const std::string& candidate) {
    if (tried) tried->push_back(candidate);
    return isFile(candidate);
  };
  if (library.find('/') != std::string::npos) {
    const std::string p = (library[0] == '/' || base_dir.empty()) ? library : base_dir + "/" + library;
    return attempt(p) ? p : std::string();
  }
  const bool is_so = library.size() > 3 &&
                     (library.compare(library.size() - 3, 3, ".so") == 0 || library.find(".so.") != std::string::npos);
  const std::string file = is_so ? library : "lib" + library + ".so";
  for (const std::string& d : pluginDirectories(search_dirs)) {
    const std::string p = d + "/" + file;
    if (attempt(p)) return p;
  }
  return {};
}

std::vector<std::string> ComponentRegistry::pluginDirectories(const std::vector<std::string>& search_dirs) {
  std::vector<std::string> dirs = search_dirs;
  for (const std::string& d : pluginPathFromEnvironment()) dirs.push_back(d);
  const std::string installed = installedPluginDirectory();
  if (!installed.empty()) dirs.push_back(installed);
  const std::string own = frameworkLibraryDir();
  if (!own.empty()) dirs.push_back(own);
  return dirs;
}

std::string ComponentRegistry::installedPluginDirectory() {
  const std::string own = frameworkLibraryDir();
  return own.empty() ? std::string() : own + "/singularis/plugins";
}

bool ComponentRegistry::isInstalledPlugin(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) == nullptr) return false;
  const std::string dir = std::filesystem::path(buf).parent_path().string();
  for (const std::string& d : {frameworkLibraryDir(), installedPluginDirectory()}) {
    char real[PATH_MAX];
    if (!d.empty() && ::realpath(d.c_str(), real) != nullptr && dir == real) return true;
  }
  return false;
}

std::vector<std::string> ComponentRegistry::installedPlugins() {
  std::vector<std::string> found;
  std::set<std::string> names;
  for (const std::string& dir : pluginDirectories()) {
    std::error_code ec;
    std::vector<std::filesystem::path> files;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.rfind("lib", 0) == 0 && name.size() > 6 && name.compare(name.size() - 3, 3, ".so") == 0)
        files.push_back(it->path());
    }
    std::sort(files.begin(), files.end());
    for (const std::filesystem::path& f : files) {
      if (!std::filesystem::is_regular_file(f, ec) || names.count(f.filename().string()) > 0) continue;
      if (!readPluginNote(f.string(), kPluginAbiVersion).ok()) continue;
      // (a library without its manifest is listed: describing it says what is missing)
      names.insert(f.filename().string());
      found.push_back(std::filesystem::absolute(f).lexically_normal().string());
    }
  }
  return found;
}

}  // namespace singularis::framework
