#include "output_path.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace singularis::cli {

void checkNoOverwrite(const std::string& option, const std::string& path, bool overwrite) {
  namespace fs = std::filesystem;
  if (path.empty()) throw UsageError(option + ": expected the name of a file to write");
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw UsageError(option + " " + path + ": " + (fs::is_directory(st) ? "is a directory" : "is not a regular file") +
                     "; expected the name of a file to write");
  if (fs::exists(st) && !overwrite)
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
