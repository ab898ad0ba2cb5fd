// The keystore's signatures of plugin manifests: with <security>, a deployment loads only code
// whose manifest the keystore's CA signed (docs/security.md, "Plugins").
#include "openssl.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/plugin_file.hpp"
#include "singularis/framework/plugin_manifest.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/security.hpp"
#include "singularis/framework/sha256.hpp"
#include "xml_document.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>

namespace singularis::framework {

namespace fs = std::filesystem;

namespace {

std::string fileDigest(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) throw SecurityError(path + ": cannot be opened: " + std::strerror(errno));
  std::string why;
  const std::string d = sha256OfDescriptor(fd, why);
  ::close(fd);
  if (d.empty()) throw SecurityError(path + ": " + why);
  return d;
}

ssl::Store caStore(const std::string& dir, ssl::Cert& ca) {
  const std::string ca_path = dir + "/ca.cert.pem";
  std::string why;
  ca = ssl::readCertificate(ca_path, why);
  if (!ca) throw SecurityError(ca_path + ": " + why);
  ssl::Store store = ssl::storeOf(ca.get());
  const std::string problem = ssl::verifyCertificate(store.get(), ca.get());
  if (!problem.empty()) throw SecurityError(ca_path + ": the CA certificate: " + problem);
  return store;
}

}  // namespace

std::string pluginSignaturePath(const std::string& dir, const std::string& library) {
  return dir + "/plugins/" + fs::path(library).filename().string() + ".manifest.p7s";
}

std::vector<std::string> deploymentPlugins(const Deployment& d) {
  std::vector<std::string> out;
  for (const PluginSpec& p : d.plugins)
    if (!p.path.empty()) out.push_back(fs::absolute(p.path).lexically_normal().string());
  for (const PluginDirSpec& p : d.plugin_dirs) {
    std::error_code ec;
    std::vector<std::string> here;
    for (fs::directory_iterator it(p.path, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.size() < 4 || name.compare(name.size() - 3, 3, ".so") != 0) continue;
      if (!fs::is_regular_file(it->path(), ec) || !fs::exists(pluginManifestPath(it->path().string()), ec)) continue;
      here.push_back(fs::absolute(it->path()).lexically_normal().string());
    }
    std::sort(here.begin(), here.end());
    out.insert(out.end(), here.begin(), here.end());
  }
  std::vector<std::string> unique;
  for (const std::string& p : out)
    if (std::find(unique.begin(), unique.end(), p) == unique.end()) unique.push_back(p);
  return unique;
}

std::vector<std::string> signPluginManifests(const std::string& dir, const std::vector<std::string>& libraries) {
  std::set<std::string> names;
  for (const std::string& lib : libraries)
    if (!names.insert(fs::path(lib).filename().string()).second)
      throw SecurityError("two plugins named " + fs::path(lib).filename().string() +
                          ": their signatures would be one file in " + dir + "/plugins");
  // Each manifest must describe its library's bytes: a signature vouches for those bytes.
  std::vector<std::pair<std::string, std::string>> texts;  // (signature file, manifest text)
  for (const std::string& lib : libraries) {
    const PluginNoteResult note = readPluginNote(lib, kPluginAbiVersion);
    if (!note.ok()) throw SecurityError(lib + ": not signed: " + note.reason);
    const std::string manifest = pluginManifestPath(lib);
    PluginManifest m;
    try {
      m = readPluginManifest(manifest);
    } catch (const PluginManifestError& e) {
      throw SecurityError(lib + ": not signed: " + e.what());
    }
    const std::string digest = fileDigest(lib);
    if (digest != m.sha256)
      throw SecurityError(lib + ": not signed: its manifest " + manifest + " gives SHA-256 " + m.sha256 +
                          ", the file has " + digest + " (rebuild or reinstall it)");
    std::string text, why;
    if (!detail::readConfigFile(manifest, kMaxPluginManifestBytes, text, why))
      throw SecurityError(manifest + ": " + why);
    texts.emplace_back(pluginSignaturePath(dir, lib), text);
  }
  if (texts.empty()) return {};
  std::string why;
  ssl::Cert ca;
  caStore(dir, ca);
  const std::string key_path = dir + "/private/ca.key.pem";
  ssl::Key key = ssl::readKey(key_path, why);
  if (!key) throw SecurityError(key_path + ": " + why);
  std::error_code ec;
  fs::create_directories(dir + "/plugins", ec);
  if (!fs::is_directory(dir + "/plugins", ec)) throw SecurityError(dir + "/plugins: cannot create the directory");
  std::vector<std::string> written;
  for (const auto& [path, text] : texts) {
    try {
      writeFileAtomically(path, ssl::smimeSign(text, ca.get(), key.get()));
    } catch (const std::exception& e) {
      throw SecurityError(path + ": " + e.what());
    }
    written.push_back(path);
  }
  return written;
}

std::string signedPluginDigest(const std::string& dir, const std::string& library) {
  const std::string path = pluginSignaturePath(dir, library);
  std::string smime, why, content;
  if (!detail::readConfigFile(path, 2 * kMaxPluginManifestBytes, smime, why))
    throw SecurityError(path + ": no signature of its manifest by the keystore's CA (" + why + ")");
  ssl::Cert ca;
  ssl::Store store = caStore(dir, ca);
  if (!ssl::smimeVerify(smime, store.get(), content, why)) throw SecurityError(path + ": " + why);
  try {
    return parsePluginManifest(content, path).sha256;
  } catch (const PluginManifestError& e) {
    throw SecurityError(std::string("signed, but not a manifest: ") + e.what());
  }
}

}  // namespace singularis::framework
