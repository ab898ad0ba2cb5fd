// A library that is not a Singularis component library but carries a forged Singularis note (the
// 28 bytes SINGULARIS_PLUGIN puts in one) and exports the two plugin symbols by hand: the note
// check lets it through, only its manifest (none is built for it) stands between it and dlopen.
// Its ELF constructor, which dlopen would run, writes the file named by SINGULARIS_TEST_MARKER; the
// tests check that this file never appears when the library is described or validated.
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

SINGULARIS_PLUGIN_NOTE(singularis::framework::kPluginAbiVersion);

extern "C" __attribute__((visibility("default"))) int singularis_plugin_abi_version() {
  return singularis::framework::kPluginAbiVersion;
}
extern "C" __attribute__((visibility("default"))) void singularis_register_components(
    singularis::framework::ComponentRegistry&) {
  mark("registration ran\n");
}
