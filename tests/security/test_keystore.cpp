// The keystore check (singularis/framework/security.hpp) against damaged keystores made here from
// a good one: an expired certificate, one from another CA, a key that is not the certificate's,
// a certificate for another subject, a permissions file signed by another CA, one that grants
// more than the deployment implies. Each is refused naming the identity and the file. The good
// keystore's files are also checked with an independent verifier, the openssl program.
#include "security/openssl.hpp"
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/security.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fw = singularis::framework;
namespace ssl = singularis::framework::ssl;
namespace fs = std::filesystem;

namespace {

// Two processes: `a` writes topic t, `b` reads it.
fw::Deployment twoProcesses() {
  fw::Deployment d;
  d.name = "keystore_test";
  d.file = "keystore_test.xml";
  d.topics.push_back({"t", "JointState", false, false, {}});
  fw::ProcessSpec a, b;
  a.name = "a";
  b.name = "b";
  fw::ComponentSpec w, r;
  w.name = "writer";
  r.name = "reader";
  fw::PortBinding out, in;
  out.direction = fw::PortDirection::kOutput;
  out.port = "out";
  out.topic = "t";
  in.direction = fw::PortDirection::kInput;
  in.port = "in";
  in.topic = "t";
  w.bindings.push_back(out);
  r.bindings.push_back(in);
  a.components.push_back(w);
  b.components.push_back(r);
  d.processes = {a, b};
  return d;
}

std::string text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class Keystore : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/singularis-keystore-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    tmp_ = tmpl;
    dir_ = (tmp_ / "ks").string();
    d_ = twoProcesses();
    ASSERT_EQ(fw::initKeystore(d_, dir_, {}), fw::KeystoreInitResult::kCreated);
    std::string why;
    ca_ = ssl::readCertificate(dir_ + "/ca.cert.pem", why);
    ca_key_ = ssl::readKey(dir_ + "/private/ca.key.pem", why);
    ASSERT_TRUE(ca_ && ca_key_) << why;
  }
  void TearDown() override { fs::remove_all(tmp_); }

  // The message of checkKeystore for identity process/a ("" if it passes).
  std::string problem(const fw::SecurityIdentity& id = fw::processIdentity("a")) {
    try {
      fw::checkKeystore(dir_, id, &d_);
    } catch (const fw::SecurityError& e) {
      return e.what();
    }
    return "";
  }

  fs::path tmp_;
  std::string dir_;
  fw::Deployment d_;
  ssl::Cert ca_;
  ssl::Key ca_key_;
};

TEST_F(Keystore, AGoodKeystorePassesForEveryIdentity) {
  for (const fw::SecurityGrant& g : fw::securityGrants(d_)) EXPECT_EQ(problem(g.identity), "") << g.identity.path();
  // Again: a keystore that matches is left as it is.
  EXPECT_EQ(fw::initKeystore(d_, dir_, {}), fw::KeystoreInitResult::kUpToDate);
}

TEST_F(Keystore, TheOpensslProgramVerifiesItsCertificatesAndSignedFiles) {
  // An independent verifier: `openssl verify` and `openssl smime -verify` (Debian's openssl).
  const std::string ca = dir_ + "/ca.cert.pem";
  EXPECT_EQ(std::system(("openssl verify -CAfile " + ca + " " + dir_ + "/process/a/cert.pem >/dev/null").c_str()), 0);
  EXPECT_EQ(std::system(("openssl smime -verify -in " + dir_ + "/process/a/permissions.p7s -CAfile " + ca +
                         " -purpose any -text -out " + tmp_.string() + "/perm.xml 2>/dev/null")
                            .c_str()),
            0);
  std::string signed_text = text(tmp_ / "perm.xml"), plain = text(dir_ + "/process/a/permissions.xml");
  signed_text.erase(std::remove(signed_text.begin(), signed_text.end(), '\r'), signed_text.end());
  EXPECT_EQ(signed_text, plain);
  // The subject the permissions name is the certificate's, as openssl prints it.
  std::FILE* p = ::popen(("openssl x509 -noout -subject -nameopt RFC2253 -in " + dir_ + "/process/a/cert.pem").c_str(), "r");
  char buf[256] = {};
  ASSERT_NE(std::fgets(buf, sizeof buf, p), nullptr);
  ::pclose(p);
  EXPECT_EQ(std::string(buf), "subject=CN=a,OU=process,O=Singularis\n");
  EXPECT_NE(plain.find("<subject_name>CN=a,OU=process,O=Singularis</subject_name>"), std::string::npos);
}

TEST_F(Keystore, AnExpiredCertificateIsNamedWithItsFile) {
  ssl::Key key = ssl::newKey();
  // Valid in 2020 only, signed by the keystore's own CA.
  ssl::Cert old = ssl::makeCertificate("CN=a,OU=process,O=Singularis", key.get(), ca_.get(), ca_key_.get(), 1577836800,
                                       1609459199, false);
  ssl::writeCertificate(dir_ + "/process/a/cert.pem", old.get());
  ssl::writeKey(dir_ + "/process/a/key.pem", key.get());
  const std::string p = problem();
  EXPECT_NE(p.find("identity 'process/a'"), std::string::npos) << p;
  EXPECT_NE(p.find(dir_ + "/process/a/cert.pem"), std::string::npos) << p;
  EXPECT_NE(p.find("certificate has expired"), std::string::npos) << p;
  EXPECT_NE(p.find("2020-12-31T23:59:59"), std::string::npos) << p;
}

TEST_F(Keystore, ACertificateOfAnotherCaIsRefused) {
  ssl::Key other_key = ssl::newKey(), key = ssl::newKey();
  const std::time_t now = std::time(nullptr);
  ssl::Cert other = ssl::makeCertificate("CN=Another CA,O=Elsewhere", other_key.get(), nullptr, nullptr, now - 60,
                                         now + 86400, true);
  ssl::Cert cert = ssl::makeCertificate("CN=a,OU=process,O=Singularis", key.get(), other.get(), other_key.get(),
                                        now - 60, now + 86400, false);
  ssl::writeCertificate(dir_ + "/process/a/cert.pem", cert.get());
  ssl::writeKey(dir_ + "/process/a/key.pem", key.get());
  const std::string p = problem();
  EXPECT_NE(p.find("/process/a/cert.pem"), std::string::npos) << p;
  EXPECT_NE(p.find("unable to get local issuer certificate"), std::string::npos) << p;
}

TEST_F(Keystore, AKeyThatIsNotTheCertificatesIsRefused) {
  fs::copy_file(dir_ + "/process/b/key.pem", dir_ + "/process/a/key.pem", fs::copy_options::overwrite_existing);
  const std::string p = problem();
  EXPECT_NE(p.find("/process/a/key.pem: the key is not the one of"), std::string::npos) << p;
}

TEST_F(Keystore, AnotherIdentitysCertificateIsRefused) {
  fs::copy_file(dir_ + "/process/b/cert.pem", dir_ + "/process/a/cert.pem", fs::copy_options::overwrite_existing);
  const std::string p = problem();
  EXPECT_NE(p.find("the certificate is for 'CN=b,OU=process,O=Singularis', expected 'CN=a,OU=process,O=Singularis'"),
            std::string::npos)
      << p;
}

TEST_F(Keystore, PermissionsSignedByAnotherCaAreRefused) {
  ssl::Key other_key = ssl::newKey();
  const std::time_t now = std::time(nullptr);
  ssl::Cert other = ssl::makeCertificate("CN=Another CA,O=Elsewhere", other_key.get(), nullptr, nullptr, now - 60,
                                         now + 86400, true);
  // The same text, granting more (every topic), signed by the other CA.
  std::string perm = text(dir_ + "/process/b/permissions.xml");
  std::ofstream(dir_ + "/process/b/permissions.p7s") << ssl::smimeSign(perm, other.get(), other_key.get());
  const std::string p = problem(fw::processIdentity("b"));
  EXPECT_NE(p.find("/process/b/permissions.p7s: its signature does not verify"), std::string::npos) << p;
}

TEST_F(Keystore, PermissionsGrantingMoreThanTheDeploymentAreRefused) {
  // Signed by the keystore's own CA (someone with its key), but b may now publish t.
  std::string perm = text(dir_ + "/process/b/permissions.xml");
  const std::string from = "        <subscribe>";
  perm.replace(perm.find(from), 0, "        <publish>\n          <topics>\n            <topic>t</topic>\n"
                                   "          </topics>\n        </publish>\n");
  std::ofstream(dir_ + "/process/b/permissions.p7s") << ssl::smimeSign(perm, ca_.get(), ca_key_.get());
  const std::string p = problem(fw::processIdentity("b"));
  EXPECT_NE(p.find("permissions.p7s: does not grant what deployment keystore_test.xml implies"), std::string::npos)
      << p;
  // And init refuses to overwrite it without force, then remakes it with force.
  EXPECT_THROW(fw::initKeystore(d_, dir_, {}), fw::SecurityError);
  fw::KeystoreInitOptions force;
  force.force = true;
  EXPECT_EQ(fw::initKeystore(d_, dir_, force), fw::KeystoreInitResult::kRemade);
  EXPECT_EQ(problem(fw::processIdentity("b")), "");
}

TEST_F(Keystore, GrantsFollowTheDeployment) {
  const std::vector<fw::SecurityGrant> g = fw::securityGrants(d_);
  ASSERT_EQ(g.size(), 5u);  // a, b, operator, recorder, replayer
  auto has = [](const std::vector<std::string>& v, const std::string& t) {
    return std::find(v.begin(), v.end(), t) != v.end();
  };
  EXPECT_TRUE(has(g[0].publish, "t"));
  EXPECT_FALSE(has(g[0].subscribe, "t"));
  EXPECT_FALSE(has(g[1].publish, "t"));
  EXPECT_TRUE(has(g[1].subscribe, "t"));
  EXPECT_EQ(g[2].identity.path(), "tool/operator");
  EXPECT_TRUE(has(g[2].publish, "singularis/switch/request"));
  EXPECT_FALSE(has(g[2].publish, "t"));
  EXPECT_TRUE(g[3].publish.empty());  // the recorder writes nothing
  // t has a writer in the deployment: not the replayer's; it describes the recorded types.
  EXPECT_EQ(g[4].publish, std::vector<std::string>{"singularis/types"});
  // Every process describes its types for the tools (docs/introspection.md, "Types on the wire").
  EXPECT_TRUE(has(g[0].publish, "singularis/types"));
  EXPECT_TRUE(has(g[1].publish, "singularis/types"));
}

}  // namespace
