#include "singularis/framework/data_paths.hpp"

#include "singularis/framework/registry.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace singularis::framework {

namespace fs = std::filesystem;

std::string installedDeployDirectory() {
  std::error_code ec;
  if (const char* env = std::getenv("SINGULARIS_DATA_DIR"); env != nullptr && *env != '\0') {
    const fs::path d = fs::path(env) / "deploy";
    return fs::is_directory(d, ec) ? d.string() : std::string();
  }
  // The framework library is <prefix>/lib/libsingularis_framework.so (in a build tree,
  // build/lib/...); the data is <prefix>/share/singularis/deploy.
  const std::string plugins = ComponentRegistry::installedPluginDirectory();  // <lib>/singularis/plugins
  if (plugins.empty()) return {};
  const fs::path d = fs::path(plugins).parent_path().parent_path().parent_path() / "share" / "singularis" / "deploy";
  if (!fs::is_directory(d, ec)) return {};
  return fs::canonical(d, ec).string();
}

std::string installedDataDirectory() {
  std::error_code ec;
  if (const char* env = std::getenv("SINGULARIS_DATA_DIR"); env != nullptr && *env != '\0')
    return fs::is_directory(fs::path(env) / "deploy", ec) ? std::string(env) : std::string();
  const std::string plugins = ComponentRegistry::installedPluginDirectory();  // <lib>/singularis/plugins
  if (plugins.empty()) return {};
  const fs::path d = fs::path(plugins).parent_path().parent_path().parent_path() / "share" / "singularis";
  return fs::is_directory(d / "deploy", ec) ? d.string() : std::string();
}

std::string resolveDataPath(const std::string& base_dir, const std::string& path) {
  if (path.empty() || path[0] == '/') return path;
  const fs::path here = base_dir.empty() ? fs::path(path) : fs::path(base_dir) / path;
  std::error_code ec;
  if (fs::exists(here, ec)) return here.string();
  const std::string data = installedDeployDirectory();
  if (!data.empty()) {
    const fs::path there = fs::path(data) / path;
    if (fs::exists(there, ec)) return there.lexically_normal().string();
  }
  return here.string();
}

std::vector<std::string> shippedDeployments() {
  std::vector<std::string> names;
  const std::string data = installedDeployDirectory();
  std::error_code ec;
  if (data.empty()) return names;
  for (fs::directory_iterator it(data, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".xml" && fs::is_regular_file(it->path(), ec))
      names.push_back(it->path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string findDeployment(const std::string& file_or_name) {
  std::error_code ec;
  const bool looks_like_path = file_or_name.find('/') != std::string::npos ||
                               (file_or_name.size() > 4 && file_or_name.compare(file_or_name.size() - 4, 4, ".xml") == 0);
  if (looks_like_path || fs::exists(file_or_name, ec)) return file_or_name;
  const std::string data = installedDeployDirectory();
  if (!data.empty() && !file_or_name.empty()) {
    const fs::path p = fs::path(data) / (file_or_name + ".xml");
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  std::string list;
  for (const std::string& n : shippedDeployments()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("no deployment '" + file_or_name + "': no such file, and no shipped deployment of that name (" +
                              (list.empty() ? std::string("no shipped deployments found") : "shipped: " + list) + ")");
}

}  // namespace singularis::framework
