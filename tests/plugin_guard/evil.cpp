// A library that is not a Singularis component library but exports, by hand, the two symbols one
// exports (no SINGULARIS_PLUGIN, so no Singularis note): only the registry's check of the file
// before dlopen can stop it. Its ELF constructor, which dlopen would run, writes the file named by
// SINGULARIS_TEST_MARKER; the tests check that this file never appears.
//
// Built a second time with SINGULARIS_TEST_FORGED_NOTE (singularis_test_forged): the same library
// with a forged Singularis note (the 28 bytes SINGULARIS_PLUGIN puts in one), which the note check
// lets through; only its manifest (none is built for it) stands between it and dlopen.
#include "singularis/framework/registry.hpp"

#include <cstdio>
#include <cstdlib>

namespace {

void mark(const char* what) {
  const char* path = std::getenv("SINGULARIS_TEST_MARKER");
  if (path == nullptr) return;
  if (std::FILE* f = std::fopen(path, "a")) {
    std::fputs(what, f);
    std::fclose(f);
  }
}

__attribute__((constructor)) void onLoad() { mark("constructor ran\n"); }

}  // namespace

#ifdef SINGULARIS_TEST_FORGED_NOTE
SINGULARIS_PLUGIN_NOTE(singularis::framework::kPluginAbiVersion);
#endif

extern "C" __attribute__((visibility("default"))) int singularis_plugin_abi_version() {
  return singularis::framework::kPluginAbiVersion;
}
extern "C" __attribute__((visibility("default"))) void singularis_register_components(
    singularis::framework::ComponentRegistry&) {
  mark("registration ran\n");
}
