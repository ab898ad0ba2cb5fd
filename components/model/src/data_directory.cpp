// Where the shipped data (robots, scenarios, profiles, deployments) is, found at run time from the
// location of the program or library that contains this code: <prefix>/share/singularis for an
// installed tree (bin/ and lib/ both sit under <prefix>), and the same layout in a build tree
// (CMake links build/share/singularis/deploy to the source tree's deploy/). Nothing is compiled in,
// so an installed tree can be moved.
#include "singularis/model/model.hpp"

#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace singularis {
namespace {

std::string canonical(const char* path) {
  char buf[PATH_MAX];
  return (path != nullptr && realpath(path, buf) != nullptr) ? std::string(buf) : std::string();
}

// <dir of the object>/../share/singularis, if it holds deploy/.
std::string besideObject(const std::string& object) {
  if (object.empty()) return {};
  const std::filesystem::path dir = std::filesystem::path(object).parent_path();
  const std::filesystem::path data = dir.parent_path() / "share" / "singularis";
  std::error_code ec;
  return std::filesystem::is_directory(data / "deploy", ec) ? data.string() : std::string();
}

}  // namespace

std::string dataDirectory() {
  if (const char* env = std::getenv("SINGULARIS_DATA_DIR"); env != nullptr && *env != '\0') return env;
  Dl_info info{};
  std::string found;
  if (dladdr(reinterpret_cast<void*>(&dataDirectory), &info) != 0 && info.dli_fname != nullptr)
    found = besideObject(canonical(info.dli_fname));
  if (found.empty()) found = besideObject(canonical("/proc/self/exe"));
  if (found.empty())
    throw ModelError("the Singularis data directory (share/singularis beside the program's bin/ or lib/) was not "
                     "found: set SINGULARIS_DATA_DIR");
  return found;
}

std::string defaultUrdfPath() { return dataDirectory() + "/deploy/robots/puma560.urdf"; }

}  // namespace singularis
