// DDS Security for a deployment (<security keystore="DIR"/>): who may do what, the keystore that
// says it in signed files, and the Fast DDS properties that switch it on for a participant.
//
// Identities: one per process of the deployment ("process/<name>") and one per tool
// ("tool/operator": switch and load requests; "tool/recorder": reads everything, writes nothing;
// "tool/replayer": writes the topics the deployment reads but does not write itself). What each may
// publish and subscribe is derived from the deployment (securityGrants): a process publishes the
// topics its components write and subscribes to those they read, plus the framework's own topics
// (supervision, status, switch replies). So only the process hosting the controllers may write the
// command topic.
//
// Keystore layout (docs/security.md):
//   DIR/keystore.txt                  what the keystore was made for (deployment, validity)
//   DIR/ca.cert.pem                   the CA: identity CA and permissions CA
//   DIR/private/ca.key.pem            its key (0600); only `security init` reads it
//   DIR/governance.xml, governance.p7s
//   DIR/<kind>/<name>/cert.pem, key.pem (0600), permissions.xml, permissions.p7s
//   DIR/plugins/<library>.manifest.p7s   each plugin's manifest (see "Plugins" below)
// The .p7s files are S/MIME signed by the CA, as `openssl smime -sign -text` writes them.
//
// Not for a real-time thread.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace singularis::framework {

struct Deployment;

// A keystore that does not exist, is not complete, does not match the deployment, or holds a bad,
// expired or mismatched certificate or a file whose signature does not verify. The message names
// the identity and the file.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SecurityIdentity {
  enum class Kind { kProcess, kTool };
  Kind kind = Kind::kProcess;
  std::string name;
  // "process/control", "tool/recorder": the identity's directory under the keystore.
  std::string path() const { return std::string(kind == Kind::kProcess ? "process/" : "tool/") + name; }
  // The certificate's subject, as the permissions file names it (RFC 4514 order).
  std::string subject() const;
};

inline SecurityIdentity processIdentity(const std::string& name) {
  return {SecurityIdentity::Kind::kProcess, name};
}
inline SecurityIdentity toolIdentity(const std::string& name) { return {SecurityIdentity::Kind::kTool, name}; }

// What one identity may publish and subscribe to (DDS topic names or fnmatch expressions).
struct SecurityGrant {
  SecurityIdentity identity;
  std::vector<std::string> publish, subscribe;
};

// Every identity of the deployment with its grant, processes first (declaration order), then the
// tools operator, recorder and replayer.
std::vector<SecurityGrant> securityGrants(const Deployment& d);

// The validity of a keystore's certificates and permissions, ISO 8601 UTC ("2026-12-17T10:00:00").
struct SecurityValidity {
  std::string not_before, not_after;
};

// The governance document: every domain; no unauthenticated participant; join, read and write
// access control; discovery, liveliness and data encrypted (AES-GCM), RTPS messages signed.
std::string governanceXml();
// The permissions document of one grant.
std::string permissionsXml(const SecurityGrant& g, const SecurityValidity& v);

struct KeystoreInitOptions {
  bool force = false;  // remake a keystore that does not match (one that security init made)
  int days = 3650;     // validity of the certificates and permissions from now
};

// What `security init` did.
enum class KeystoreInitResult { kCreated, kUpToDate, kRemade };

// Creates the keystore `dir` for deployment `d` (openssl, no network). A keystore that exists and
// matches the deployment (every file present and valid, the same grants) is left as it is
// (kUpToDate); one that does not match is refused with a SecurityError unless `force`, which
// remakes it: it removes the files the keystore's manifest says init made (and the directories
// they leave empty), nothing else. `dir` must be an empty directory, a keystore, or not exist: a
// file, a device or a directory that holds anything but a keystore is refused with
// OutputFileError (atomic_file.hpp), `force` or not, and nothing is changed. The keystore is
// written beside `dir` and renamed into place: a failure leaves nothing half made.
KeystoreInitResult initKeystore(const Deployment& d, const std::string& dir, const KeystoreInitOptions& o);

// Checks, before anything starts, everything Fast DDS will read for `identity` of keystore `dir`:
// every file present; the certificate signed by the CA, valid now, matching its key; the
// governance and permissions signed by the CA; and, when `d` is given, that they say what the
// deployment implies (the keystore was made for this deployment as it is now). Throws
// SecurityError("<identity>: <file>: <what is wrong>").
void checkKeystore(const std::string& dir, const SecurityIdentity& identity, const Deployment* d);

// Plugins. With security, a deployment loads only the code the keystore's CA vouches for: each
// library's manifest (plugin_manifest.hpp, with the SHA-256 of its bytes) signed by the CA, as
// DIR/plugins/<library file name>.manifest.p7s (S/MIME, as the permissions). initKeystore signs
// those of deploymentPlugins(d) when it makes a keystore; signPluginManifests signs them again
// (singularis security sign-plugins), after a plugin was rebuilt or added to a <plugin_dir>.
std::string pluginSignaturePath(const std::string& dir, const std::string& library);
// The deployment's <plugin> files and the libraries with a manifest directly in its <plugin_dir>s
// (absolute paths; what `switch --load` may take).
std::vector<std::string> deploymentPlugins(const Deployment& d);
// Signs each library's manifest with the CA of keystore `dir` (its private key), after checking
// that the manifest describes the library's bytes (note, manifest, digest). Returns the files
// written. Throws SecurityError naming the library or the file.
std::vector<std::string> signPluginManifests(const std::string& dir, const std::vector<std::string>& libraries);
// The SHA-256 that the CA of keystore `dir` signed for `library` (its signature verified against
// DIR/ca.cert.pem). Throws SecurityError naming the signature file: missing, not signed by that
// CA, not a manifest.
std::string signedPluginDigest(const std::string& dir, const std::string& library);

// The participant properties (dds.sec.*) that make a participant use `identity` of keystore
// `dir`: PKI-DH authentication, permissions access control, AES-GCM-GMAC cryptography.
std::vector<std::pair<std::string, std::string>> securityProperties(const std::string& dir,
                                                                    const SecurityIdentity& identity);

}  // namespace singularis::framework
