// The embedded IDL files (generated table, see idl/CMakeLists.txt).
#pragma once

#include <cstddef>

namespace singularis::msg::detail {

struct IdlFile {
  const char* name;  // "JointState.idl"
  const char* text;  // the file's text, verbatim
};

extern const IdlFile kIdlFiles[];
extern const std::size_t kIdlFileCount;

}  // namespace singularis::msg::detail
