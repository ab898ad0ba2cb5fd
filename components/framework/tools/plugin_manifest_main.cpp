// singularis-plugin-manifest: writes a component library's manifest beside it (plugin_manifest.hpp).
//
//   singularis-plugin-manifest LIBRARY            loads LIBRARY (the build's freshly linked output:
//                                                 its note checked, no manifest needed), reads its
//                                                 registration, writes LIBRARY.manifest.json, then
//                                                 describes LIBRARY from that file and checks that
//                                                 every declaration reads back the same
//   singularis-plugin-manifest --rehash LIBRARY   rewrites LIBRARY.manifest.json with the digest of
//                                                 LIBRARY's bytes, running nothing (the installed
//                                                 copy, whose RUNPATH the installation rewrote)
//
// Run by the build (SingularisPlugin.cmake); exit 0, or 1 with one line on stderr.
#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/plugin_manifest.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/sha256.hpp"

#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace fw = singularis::framework;

namespace {

std::string digestOf(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot be opened: " + std::strerror(errno));
  std::string why;
  const std::string d = fw::sha256OfDescriptor(fd, why);
  ::close(fd);
  if (d.empty()) throw std::runtime_error(path + ": " + why);
  return d;
}

// Every declaration of a component, as text: what the real and the described component must share.
std::string declarations(const fw::Component& c) {
  std::ostringstream o;
  for (const fw::PortBase* p : c.ports())
    o << "port " << p->name() << " " << fw::toString(p->direction()) << " " << p->type().dds_name << " "
      << p->type().name << " " << p->type().bounded << " " << p->type().max_serialized_size << " optional "
      << p->options().optional << " command " << p->options().command << " depth " << p->options().depth
      << " lossless " << p->options().lossless << ": " << p->description() << "\n";
  for (const fw::ParameterBase* p : c.parameters()) {
    o << "parameter " << p->name() << " " << fw::toString(p->kind()) << " required " << p->required() << " default '"
      << p->defaultText() << "' accepted '" << p->constraintText() << "' wide " << p->deploymentWide() << " role "
      << fw::toString(p->role()) << " choices";
    for (const std::string& ch : p->choices()) o << " " << ch;
    o << ": " << p->description() << "\n";
  }
  for (const fw::CounterSpec& k : c.declaredCounters()) o << "counter " << k.name << ": " << k.description << "\n";
  return o.str();
}

void checkReadsBack(const fw::ComponentRegistry& real, const std::string& library) {
  fw::ComponentRegistry described;
  described.describePlugin(library);
  for (const std::string& name : real.typeNames()) {
    const fw::ComponentRegistry::Entry& r = *real.find(name);
    if (r.library.empty()) continue;
    const fw::ComponentRegistry::Entry* d = described.find(name);
    if (d == nullptr) throw std::runtime_error("component type '" + name + "' is missing from the manifest");
    const std::string a = declarations(*r.make()), b = declarations(*d->make());
    if (a != b || r.description != d->description)
      throw std::runtime_error("component type '" + name + "' reads back otherwise from the manifest:\n" + a + "---\n" + b);
  }
  for (const fw::TopicType* t : real.topicTypes()) {
    const fw::TopicType* u = described.findTopicType(t->dds_name);
    if (u == nullptr || u->name != t->name || u->idl != t->idl || u->bounded != t->bounded ||
        u->max_serialized_size != t->max_serialized_size)
      throw std::runtime_error("topic type " + t->dds_name + " reads back otherwise from the manifest");
  }
  if (described.typeNames().size() != real.typeNames().size())
    throw std::runtime_error("the manifest describes other component types than the library registers");
}

}  // namespace

int main(int argc, char** argv) {
  const bool rehash = argc == 3 && std::strcmp(argv[1], "--rehash") == 0;
  if (!(argc == 2 && argv[1][0] != '-') && !rehash) {
    std::cerr << "usage: singularis-plugin-manifest LIBRARY | singularis-plugin-manifest --rehash LIBRARY\n";
    return 1;
  }
  const std::string library = argv[argc - 1];
  const std::string manifest = fw::pluginManifestPath(library);
  try {
    const fw::PluginNoteResult note = fw::readPluginNote(library, fw::kPluginAbiVersion);
    if (!note.ok()) throw std::runtime_error(library + ": " + note.reason);
    if (rehash) {
      fw::PluginManifest m = fw::readPluginManifest(manifest);
      m.sha256 = digestOf(library);
      fw::writeFileAtomically(manifest, fw::manifestText(m));
      return 0;
    }
    fw::ComponentRegistry registry;
    registry.loadBuildOutput(library);
    char real[PATH_MAX];
    if (::realpath(library.c_str(), real) == nullptr) throw std::runtime_error(library + ": no such file");
    fw::writeFileAtomically(manifest, fw::manifestText(fw::manifestOf(registry, real, digestOf(library))));
    try {
      checkReadsBack(registry, library);
    } catch (...) {
      ::unlink(manifest.c_str());
      throw;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "singularis-plugin-manifest: " << library << ": " << e.what() << "\n";
    return 1;
  }
}
