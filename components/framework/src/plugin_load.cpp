// ComponentRegistry: loading a plugin (checked as files, then the descriptor checked dlopened), describing
// one from its manifest, and the build's own loading of a fresh library.
#include "described_component.hpp"
#include "singularis/framework/plugin_file.hpp"
#include "singularis/framework/plugin_manifest.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/sha256.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

namespace singularis::framework {
namespace {

std::string absolute(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) != nullptr) return buf;
  return path;
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int get() const { return fd_; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

[[noreturn]] void refuse(const std::string& path_in, const std::string& why) {
  throw PluginError("plugin '" + path_in + "' not loaded: " + why);
}

// The file opened for reading, with its Singularis note checked (of this ABI version).
int openChecked(const std::string& path, const std::string& path_in) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) refuse(path_in, std::string("cannot be opened: ") + std::strerror(errno));
  Descriptor d(fd);
  const PluginNoteResult note = readPluginNote(fd, kPluginAbiVersion);
  if (!note.ok()) refuse(path_in, note.reason);
  return d.release();
}

// The manifest beside the library, made for this ABI version.
PluginManifest manifestBeside(const std::string& path, const std::string& path_in) {
  PluginManifest m;
  try {
    m = readPluginManifest(pluginManifestPath(path));
  } catch (const PluginManifestError& e) {
    refuse(path_in, e.what());
  }
  if (m.abi_version != kPluginAbiVersion)
    refuse(path_in, m.file + ": field 'abi_version': " + std::to_string(m.abi_version) + ", this framework has " +
                        std::to_string(kPluginAbiVersion) + ": rebuild it");
  return m;
}

void checkDigest(const std::string& path_in, const PluginManifest& m, const std::string& actual) {
  if (actual == m.sha256) return;
  refuse(path_in, "its bytes are not the ones its manifest describes: " + m.file + ":" + std::to_string(m.sha256_line) +
                      " gives SHA-256 " + m.sha256 + ", the file has " + actual + " (rebuild or reinstall it)");
}

// The descriptors dlopened in this process, by the digest of the bytes they were checked for:
// kept open for the life of the process (the loader knows each library by its /proc/self/fd/N
// name, which must never name another file), and reused for the same bytes found again.
std::mutex& mappedMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, int>& mapped() {
  static std::map<std::string, int> m;
  return m;
}

// dlopen of /proc/self/fd/N finds the libraries the plugin needs by its RUNPATH; "$ORIGIN" there would be
// /proc/self/fd. Those in its $ORIGIN directories that the process has not loaded yet are loaded
// first, by their path, as the loader would have found them beside the library's real file.
void preloadOriginDependencies(int fd, const std::string& real_dir) {
  const PluginDependencies deps = readPluginDependencies(fd);
  std::vector<std::string> dirs;
  for (const std::string& r : deps.runpath) {
    std::string d = r;
    for (const char* token : {"${ORIGIN}", "$ORIGIN"})
      for (std::size_t at = d.find(token); at != std::string::npos; at = d.find(token, at + real_dir.size()))
        d.replace(at, std::strlen(token), real_dir);
    if (d != r) dirs.push_back(d);
  }
  if (dirs.empty()) return;
  for (const std::string& name : deps.needed) {
    if (name.find('/') != std::string::npos) continue;
    if (void* h = ::dlopen(name.c_str(), RTLD_LAZY | RTLD_NOLOAD)) {
      ::dlclose(h);
      continue;
    }
    for (const std::string& d : dirs) {
      const std::string candidate = d + "/" + name;
      if (::access(candidate.c_str(), R_OK) != 0) continue;
      ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);  // (a failure shows in the plugin's dlerror)
      break;
    }
  }
}

// Who besides its owner may write the file: an in-place rewrite between the digest and the load
// would change the bytes the loader maps ("" if nobody).
std::string writableByOthers(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return std::string("cannot be read: ") + std::strerror(errno);
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) == 0) return {};
  return std::string("it is writable by ") + ((st.st_mode & S_IWOTH) ? "anyone" : "its group") +
         ", which could change it between the check of its bytes and their load (chmod go-w it)";
}

}  // namespace

void ComponentRegistry::loadPlugin(const std::string& path_in, const std::string& sha256,
                                   const std::string& sha256_source) {
  const std::string path = absolute(path_in);
  if (std::find(plugins_.begin(), plugins_.end(), path) != plugins_.end()) return;
  if (std::find(described_.begin(), described_.end(), path) != described_.end())
    throw PluginError("plugin '" + path_in + "' was described from its manifest in this registry: it cannot be loaded too");
  // Read, not loaded: dlopen would run the file's ELF constructors, whatever the file is.
  Descriptor file(openChecked(path, path_in));
  const PluginManifest manifest = manifestBeside(path, path_in);
  if (const std::string why = writableByOthers(file.get()); !why.empty()) refuse(path_in, why);
  std::string why;
  const std::string digest = sha256OfDescriptor(file.get(), why);
  if (digest.empty()) refuse(path_in, why);
  checkDigest(path_in, manifest, digest);
  if (!sha256.empty() && digest != sha256)
    refuse(path_in, "its bytes have SHA-256 " + digest + ", not the " + sha256 + " " +
                        (sha256_source.empty() ? std::string("required of it") : sha256_source));
  preloadOriginDependencies(file.get(), std::filesystem::path(path).parent_path().string());

  // dlopen the descriptor just hashed, not the path: whatever the path names by now, the loader
  // maps the file whose bytes were checked.
  void* handle = nullptr;
  {
    const std::lock_guard<std::mutex> lock(mappedMutex());
    auto it = mapped().find(digest);
    const int fd = it != mapped().end() ? it->second : file.get();
    const std::string name = "/proc/self/fd/" + std::to_string(fd);
    ::dlerror();
    handle = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      // (the loader names the library by its /proc/self/fd name: say the file's)
      const char* err = ::dlerror();
      std::string e = err ? err : "unknown dlopen error";
      for (std::size_t at = e.find(name); at != std::string::npos; at = e.find(name, at + path.size()))
        e.replace(at, name.size(), path);
      throw PluginError("cannot load plugin '" + path_in + "': " + e);
    }
    if (it == mapped().end()) mapped().emplace(digest, file.release());
  }
  registerLoaded(handle, path_in, path);
}

void ComponentRegistry::loadBuildOutput(const std::string& path_in) {
  const std::string path = absolute(path_in);
  if (std::find(plugins_.begin(), plugins_.end(), path) != plugins_.end()) return;
  Descriptor file(openChecked(path, path_in));
  ::dlerror();
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = ::dlerror();
    throw PluginError("cannot load plugin '" + path_in + "': " + (err ? err : "unknown dlopen error"));
  }
  registerLoaded(handle, path_in, path);
}

void ComponentRegistry::registerLoaded(void* handle, const std::string& path_in, const std::string& path) {
  using AbiFn = int (*)();
  using RegisterFn = void (*)(ComponentRegistry&);
  auto abi = reinterpret_cast<AbiFn>(::dlsym(handle, "singularis_plugin_abi_version"));
  auto reg = reinterpret_cast<RegisterFn>(::dlsym(handle, "singularis_register_components"));
  // A second line: the note said Singularis, the symbols must agree.
  if (abi == nullptr || reg == nullptr) {
    ::dlclose(handle);
    throw PluginError("plugin '" + path_in + "' is not a Singularis component library: it does not export " +
                      std::string(abi == nullptr ? "singularis_plugin_abi_version" : "singularis_register_components") +
                      " (define its registration function with SINGULARIS_PLUGIN)");
  }
  if (abi() != kPluginAbiVersion) {
    const int v = abi();
    ::dlclose(handle);
    throw PluginError("plugin '" + path_in + "' was built for plugin ABI version " + std::to_string(v) +
                      ", this framework has version " + std::to_string(kPluginAbiVersion) + ": rebuild it");
  }
  // Registration is all or nothing: on failure, remove what this library registered.
  const std::size_t before = entries_.size();
  const std::size_t types_before = topic_types_.size();
  loading_ = path;
  try {
    reg(*this);
  } catch (const std::exception& e) {
    loading_.clear();
    entries_.resize(before);
    topic_types_.resize(types_before);
    throw PluginError("plugin '" + path_in + "': registration failed: " + e.what());
  }
  loading_.clear();
  plugins_.push_back(path);
  handles_.push_back(handle);
}

void ComponentRegistry::describePlugin(const std::string& path_in) {
  const std::string path = absolute(path_in);
  if (std::find(described_.begin(), described_.end(), path) != described_.end()) return;
  if (std::find(plugins_.begin(), plugins_.end(), path) != plugins_.end())
    throw PluginError("plugin '" + path_in + "' is loaded in this registry: it cannot be described too");
  std::shared_ptr<const PluginManifest> m;
  {
    Descriptor file(openChecked(path, path_in));
    m = std::make_shared<const PluginManifest>(manifestBeside(path, path_in));
    std::string why;
    const std::string digest = sha256OfDescriptor(file.get(), why);
    if (digest.empty()) refuse(path_in, why);
    checkDigest(path_in, *m, digest);
  }
  // All or nothing, as a registration.
  const std::size_t before = entries_.size();
  const std::size_t types_before = topic_types_.size();
  try {
    std::map<std::string, const TopicType*> types;  // by DDS name: what the ports refer to
    for (const TopicType* t : topic_types_) types.emplace(t->dds_name, t);
    for (const ManifestTopicType& t : m->topic_types) {
      if (const TopicType* have = findTopicType(t.dds_name)) {
        if (have->name != t.name)
          throw PluginError("topic type " + t.dds_name + " is registered twice: as '" + have->name + "' and as '" +
                            t.name + "'");
        types[t.dds_name] = have;
        continue;
      }
      if (const TopicType* have = findTopicType(t.name); have != nullptr && t.registered)
        throw PluginError("topic type name '" + t.name + "' is already " + have->dds_name);
      TopicType& owned = described_types_.emplace_back();
      owned.name = t.name;
      owned.dds_name = t.dds_name;
      owned.sample_size = static_cast<std::size_t>(t.sample_size);
      owned.bounded = t.bounded;
      owned.max_serialized_size = t.max_serialized_size;
      owned.idl = t.idl;
      types[t.dds_name] = &owned;
      if (t.registered) topic_types_.push_back(&owned);
    }
    loading_ = path;
    for (const ManifestComponent& c : m->components) {
      std::vector<const TopicType*> port_types;
      for (const ManifestPort& p : c.ports) port_types.push_back(types.at(p.type));
      // Built once now, so that a declaration the framework refuses is found here, not by a reader.
      try {
        detail::DescribedComponent probe(c, port_types, path);
      } catch (const std::logic_error& e) {
        throw PluginError(m->file + ": component type '" + c.type + "': " + e.what());
      }
      const ManifestComponent* spec = &c;
      add(c.type, c.description, [m, spec, port_types, path] {
        return std::unique_ptr<Component>(new detail::DescribedComponent(*spec, port_types, path));
      });
      entries_.back().described = true;
    }
    loading_.clear();
  } catch (const PluginError& e) {
    loading_.clear();
    entries_.resize(before);
    topic_types_.resize(types_before);
    throw PluginError("plugin '" + path_in + "' not described: " + e.what());
  }
  described_.push_back(path);
}

}  // namespace singularis::framework
