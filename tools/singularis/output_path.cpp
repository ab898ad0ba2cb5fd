#include "output_path.hpp"

#include "singularis/framework/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace singularis::cli {

void checkNoOverwrite(const std::string& option, const std::string& path, bool overwrite) {
  if (path.empty()) throw UsageError(option + ": expected the name of a file to write");
  // The one rule of outputs (framework/atomic_file.hpp): only a regular file, or a symlink to one.
  if (const std::string kind = framework::nonRegularKind(path); !kind.empty())
    throw UsageError(option + " " + path + ": is " + kind + " (an output is written only to a regular file)");
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !overwrite)
    throw UsageError(option + " " + path + ": the file exists; give --overwrite to replace it");
}

void checkOutputPath(const std::string& option, const std::string& path, bool overwrite) {
  namespace fs = std::filesystem;
  checkNoOverwrite(option, path, overwrite);
  std::error_code ec;
  const fs::path dir = fs::absolute(path, ec).parent_path();
  if (!fs::is_directory(dir, ec))
    throw UsageError(option + " " + path + ": the directory " + dir.string() + " does not exist");
  if (access(dir.c_str(), W_OK) != 0)
    throw UsageError(option + " " + path + ": cannot write in " + dir.string() + " (" + std::strerror(errno) + ")");
}

void checkOutputPaths(const Args& args, const std::vector<std::string>& options) {
  for (const std::string& o : options)
    if (args.has(o)) checkNoOverwrite("--" + o, args.get(o), args.has("overwrite"));
}

}  // namespace singularis::cli
