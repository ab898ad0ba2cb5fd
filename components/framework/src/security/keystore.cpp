// The keystore of a secure deployment: made by initKeystore (`singularis security init`), checked
// by checkKeystore before any participant of a process or a tool is created.
#include "openssl.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/security.hpp"
#include "xml_document.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

namespace singularis::framework {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = "keystore.txt";
constexpr std::size_t kMaxFile = 1 << 20;

struct Manifest {
  std::string deployment;
  SecurityValidity validity;
  std::vector<std::string> identities;  // "process/control", ...
};

// Every file of a keystore is far below this.
bool readSmall(const std::string& path, std::string& text) {
  std::string why;
  return detail::readConfigFile(path, kMaxFile, text, why);
}

std::string manifestText(const Deployment& d, const SecurityValidity& v, const std::vector<SecurityGrant>& grants) {
  std::string t =
      "# A Singularis keystore, made by singularis security init (docs/security.md). Do not edit:\n"
      "# the signed permissions files repeat what it says.\n"
      "format 1\n"
      "deployment " + d.name + "\n" +
      "not_before " + v.not_before + "\n" + "not_after " + v.not_after + "\n";
  for (const SecurityGrant& g : grants) t += "identity " + g.identity.path() + "\n";
  return t;
}

// False when `dir` holds no readable manifest.
bool readManifest(const std::string& dir, Manifest& m, std::string& why) {
  std::string text;
  if (!readSmall(dir + "/" + kManifest, text)) {
    std::error_code ec;
    why = dir + ": not a Singularis keystore (" +
          (std::filesystem::is_directory(dir, ec) ? "no " + std::string(kManifest) : std::string("no such directory")) +
          ")";
    return false;
  }
  std::istringstream in(text);
  std::string line;
  bool format = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t sp = line.find(' ');
    const std::string key = line.substr(0, sp), value = sp == std::string::npos ? "" : line.substr(sp + 1);
    if (key == "format") format = value == "1";
    else if (key == "deployment") m.deployment = value;
    else if (key == "not_before") m.validity.not_before = value;
    else if (key == "not_after") m.validity.not_after = value;
    else if (key == "identity") m.identities.push_back(value);
  }
  if (!format || m.validity.not_before.empty() || m.validity.not_after.empty()) {
    why = dir + "/" + kManifest + ": not a keystore manifest of format 1";
    return false;
  }
  return true;
}

// The verified content of a signed file, or a SecurityError naming it.
std::string verifiedContent(const std::string& who, const std::string& path, X509_STORE* store) {
  std::string smime, content, why;
  if (!readSmall(path, smime)) throw SecurityError(who + ": " + path + ": missing or unreadable");
  if (!ssl::smimeVerify(smime, store, content, why)) throw SecurityError(who + ": " + path + ": " + why);
  return content;
}

const SecurityGrant* grantOf(const std::vector<SecurityGrant>& grants, const SecurityIdentity& id) {
  for (const SecurityGrant& g : grants)
    if (g.identity.path() == id.path()) return &g;
  return nullptr;
}

std::string remake(const Deployment& d) {
  return " (remake it: singularis security init " + d.file + " --keystore DIR --force)";
}

}  // namespace

void checkKeystore(const std::string& dir, const SecurityIdentity& identity, const Deployment* d) {
  const std::string who = "identity '" + identity.path() + "'";
  Manifest m;
  std::string why;
  if (!readManifest(dir, m, why))
    throw SecurityError(who + ": " + why + (d ? " (make it: singularis security init " + d->file + " --keystore " + dir + ")" : ""));
  if (d != nullptr && m.deployment != d->name)
    throw SecurityError(who + ": keystore " + dir + " was made for deployment '" + m.deployment + "', not '" +
                        d->name + "'" + remake(*d));
  bool listed = false;
  for (const std::string& i : m.identities) listed = listed || i == identity.path();
  if (!listed)
    throw SecurityError(who + ": not in keystore " + dir + " (made for deployment '" + m.deployment + "')" +
                        (d ? remake(*d) : std::string()));
  const std::string ca_path = dir + "/ca.cert.pem";
  ssl::Cert ca = ssl::readCertificate(ca_path, why);
  if (!ca) throw SecurityError(who + ": " + ca_path + ": " + why);
  ssl::Store store = ssl::storeOf(ca.get());
  const std::string ca_problem = ssl::verifyCertificate(store.get(), ca.get());
  if (!ca_problem.empty())
    throw SecurityError(who + ": " + ca_path + ": the CA certificate (valid until " + ssl::notAfter(ca.get()) +
                        " UTC): " + ca_problem);

  const std::string base = dir + "/" + identity.path() + "/";
  const std::string cert_path = base + "cert.pem", key_path = base + "key.pem";
  ssl::Cert cert = ssl::readCertificate(cert_path, why);
  if (!cert) throw SecurityError(who + ": " + cert_path + ": " + why);
  const std::string problem = ssl::verifyCertificate(store.get(), cert.get());
  if (!problem.empty())
    throw SecurityError(who + ": " + cert_path + ": " + problem + " (valid until " + ssl::notAfter(cert.get()) +
                        " UTC; issued by the keystore's CA " + ca_path + "?)");
  if (ssl::subjectOf(cert.get()) != identity.subject())
    throw SecurityError(who + ": " + cert_path + ": the certificate is for '" + ssl::subjectOf(cert.get()) +
                        "', expected '" + identity.subject() + "'");
  ssl::Key key = ssl::readKey(key_path, why);
  if (!key) throw SecurityError(who + ": " + key_path + ": " + why);
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ssl::lastError();
    throw SecurityError(who + ": " + key_path + ": the key is not the one of " + cert_path);
  }

  const std::string gov = verifiedContent(who, dir + "/governance.p7s", store.get());
  if (gov != governanceXml())
    throw SecurityError(who + ": " + dir + "/governance.p7s: not the governance this framework writes" +
                        (d ? remake(*d) : std::string()));
  const std::string perm_path = base + "permissions.p7s";
  const std::string perm = verifiedContent(who, perm_path, store.get());
  if (d != nullptr) {
    const std::vector<SecurityGrant> grants = securityGrants(*d);
    const SecurityGrant* g = grantOf(grants, identity);
    if (g == nullptr) throw SecurityError(who + ": deployment '" + d->name + "' has no such identity");
    if (perm != permissionsXml(*g, m.validity))
      throw SecurityError(who + ": " + perm_path + ": does not grant what deployment " + d->file +
                          " implies (the deployment changed since the keystore was made)" + remake(*d));
  } else if (perm.find("<subject_name>" + identity.subject() + "</subject_name>") == std::string::npos) {
    throw SecurityError(who + ": " + perm_path + ": not the permissions of '" + identity.subject() + "'");
  }
  const std::time_t now = std::time(nullptr);
  if (ssl::isoTime(now) > m.validity.not_after)
    throw SecurityError(who + ": " + perm_path + ": the permissions expired on " + m.validity.not_after + " UTC");
}

namespace {

// The files and directories `security init` makes for these identities, relative to the
// keystore's directory (directories after the files they hold). Empty when an identity is not
// "process/NAME" or "tool/NAME" with a plain name: a manifest that names anything else was not
// made here, and nothing is removed on its word.
bool keystoreEntries(const std::vector<std::string>& identities, std::vector<std::string>& files,
                     std::vector<std::string>& dirs) {
  static const std::regex plain("^(process|tool)/[A-Za-z0-9_][A-Za-z0-9_.-]*$");
  files = {kManifest, "ca.cert.pem", "private/ca.key.pem", "governance.xml", "governance.p7s"};
  dirs = {};
  for (const std::string& id : identities) {
    if (!std::regex_match(id, plain) || id.find("..") != std::string::npos) return false;
    for (const char* f : {"cert.pem", "key.pem", "permissions.xml", "permissions.p7s"}) files.push_back(id + "/" + f);
    dirs.push_back(id);
  }
  dirs.insert(dirs.end(), {"process", "tool", "private"});
  return true;
}

// Removes what `security init` made in `dir` (the entries of its manifest's identities) and
// nothing else: a file not named there, a directory that still holds one, stay.
void removeKeystoreFiles(const fs::path& dir, const std::vector<std::string>& files,
                         const std::vector<std::string>& dirs) {
  std::error_code ec;
  for (const std::string& f : files) {
    const fs::file_status st = fs::symlink_status(dir / f, ec);
    if (fs::is_regular_file(st) || fs::is_symlink(st)) fs::remove(dir / f, ec);
  }
  for (const std::string& d : dirs) ::rmdir((dir / d).c_str());  // only when empty
}

}  // namespace

KeystoreInitResult initKeystore(const Deployment& d, const std::string& dir, const KeystoreInitOptions& o) {
  const std::vector<SecurityGrant> grants = securityGrants(d);
  std::error_code ec;
  const bool exists = fs::exists(fs::symlink_status(dir, ec));
  if (exists && !fs::is_directory(dir, ec)) {
    const std::string kind = nonRegularKind(dir);
    throw OutputFileError("keystore '" + dir + "': is " + (kind.empty() ? std::string("a file") : kind) +
                          ", not a directory (nothing changed)");
  }
  std::vector<std::string> old_files, old_dirs;  // what --force removes
  if (exists) {
    Manifest m;
    std::string why;
    const bool keystore = readManifest(dir, m, why);
    if (!keystore && !fs::is_empty(dir, ec))
      throw OutputFileError(why + " and is not empty: security init writes only into an empty directory or a keystore it "
                            "made (--force replaces only such a keystore; nothing changed)");
    if (keystore && !keystoreEntries(m.identities, old_files, old_dirs))
      throw OutputFileError("keystore '" + dir + "': its " + kManifest +
                            " names an identity that security init does not make: not replaced (nothing changed)");
    if (keystore && !o.force) {
      std::string mismatch;
      std::vector<std::string> ids;
      for (const SecurityGrant& g : grants) ids.push_back(g.identity.path());
      if (ids != m.identities) mismatch = "its identities are not the deployment's processes and tools";
      for (std::size_t i = 0; mismatch.empty() && i < grants.size(); ++i) {
        try {
          checkKeystore(dir, grants[i].identity, &d);
        } catch (const SecurityError& e) {
          mismatch = e.what();
        }
      }
      if (mismatch.empty()) return KeystoreInitResult::kUpToDate;
      throw SecurityError("keystore " + dir + " does not match deployment " + d.file + ": " + mismatch +
                          "; --force remakes it");
    }
  }
  if (o.days < 1) throw SecurityError("--days: expected at least 1");

  // Made in a directory beside the target, then renamed into place.
  const fs::path target = fs::absolute(dir).lexically_normal();
  fs::path parent = target.parent_path();
  fs::create_directories(parent, ec);  // (deploy/keystores/ of a fresh clone)
  if (!fs::is_directory(parent, ec)) throw SecurityError(parent.string() + ": cannot create the directory");
  std::string tmpl = (parent / (target.filename().string() + ".tmp-XXXXXX")).string();
  if (::mkdtemp(tmpl.data()) == nullptr)
    throw SecurityError(parent.string() + ": cannot create a directory (" + std::strerror(errno) + ")");
  const std::string tmp = tmpl;
  try {
    const std::time_t now = std::time(nullptr);
    const std::time_t from = now - 3600, to = now + static_cast<std::time_t>(o.days) * 86400;
    const SecurityValidity v{ssl::isoTime(from), ssl::isoTime(to)};
    fs::create_directories(tmp + "/private");
    ::chmod((tmp + "/private").c_str(), 0700);
    ssl::Key ca_key = ssl::newKey();
    ssl::Cert ca = ssl::makeCertificate("CN=Singularis CA " + d.name + ",O=Singularis", ca_key.get(), nullptr, nullptr,
                                        from, to, true);
    ssl::writeCertificate(tmp + "/ca.cert.pem", ca.get());
    ssl::writeKey(tmp + "/private/ca.key.pem", ca_key.get());
    const std::string gov = governanceXml();
    writeFileAtomically(tmp + "/governance.xml", gov);
    writeFileAtomically(tmp + "/governance.p7s", ssl::smimeSign(gov, ca.get(), ca_key.get()));
    for (const SecurityGrant& g : grants) {
      const std::string base = tmp + "/" + g.identity.path();
      fs::create_directories(base);
      ssl::Key key = ssl::newKey();
      ssl::Cert cert = ssl::makeCertificate(g.identity.subject(), key.get(), ca.get(), ca_key.get(), from, to, false);
      ssl::writeCertificate(base + "/cert.pem", cert.get());
      ssl::writeKey(base + "/key.pem", key.get());
      const std::string perm = permissionsXml(g, v);
      writeFileAtomically(base + "/permissions.xml", perm);
      writeFileAtomically(base + "/permissions.p7s", ssl::smimeSign(perm, ca.get(), ca_key.get()));
    }
    writeFileAtomically(tmp + "/" + kManifest, manifestText(d, v, grants));
    // The old keystore's own files go; anything else in the directory stays. An empty directory is
    // replaced by the new one whole (rename); otherwise the new files are moved in one by one.
    if (exists) removeKeystoreFiles(target, old_files, old_dirs);
    if (!exists || fs::is_empty(target, ec)) {
      fs::rename(tmp, target);
    } else {
      std::vector<std::string> files, dirs;
      std::vector<std::string> ids;
      for (const SecurityGrant& g : grants) ids.push_back(g.identity.path());
      keystoreEntries(ids, files, dirs);
      for (const std::string& f : files) {
        fs::create_directories((target / f).parent_path());
        fs::rename(fs::path(tmp) / f, target / f);
      }
      ::chmod((target / "private").c_str(), 0700);
      fs::remove_all(tmp, ec);
    }
  } catch (const SecurityError&) {
    fs::remove_all(tmp, ec);
    throw;
  } catch (const std::exception& e) {  // a file that could not be written, a rename
    fs::remove_all(tmp, ec);
    throw SecurityError(e.what());
  }
  // The code the deployment may load, vouched for by the new CA.
  signPluginManifests(dir, deploymentPlugins(d));
  return exists ? KeystoreInitResult::kRemade : KeystoreInitResult::kCreated;
}

}  // namespace singularis::framework
