// A plugin that claims another ABI version: the registry must refuse it before registering.
#include "singularis/framework/registry.hpp"

extern "C" __attribute__((visibility("default"))) int singularis_plugin_abi_version() { return 9999; }
extern "C" __attribute__((visibility("default"))) void singularis_register_components(
    singularis::framework::ComponentRegistry&) {}
