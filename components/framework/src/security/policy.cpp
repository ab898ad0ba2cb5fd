// Who may publish and subscribe to what, derived from the deployment, and the governance and
// permissions documents that say it (the DDS Security specification's XML, as Fast DDS reads it).
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/framework/security.hpp"
#include "singularis/framework/type_advertisement.hpp"
#include "xml_document.hpp"

#include <algorithm>

namespace singularis::framework {

namespace {

// The framework's topics between the processes (runtime/barrier.cpp) and of the switch service.
constexpr const char* kProcessTopic = "singularis/processes";
constexpr const char* kHeartbeatTopic = "singularis/heartbeat";

void add(std::vector<std::string>& v, const std::string& topic) {
  if (std::find(v.begin(), v.end(), topic) == v.end()) v.push_back(topic);
}

void topics(std::string& x, const char* what, const std::vector<std::string>& v) {
  if (v.empty()) return;
  x += "        <" + std::string(what) + ">\n          <topics>\n";
  for (const std::string& t : v) x += "            <topic>" + detail::xmlEscape(t) + "</topic>\n";
  x += "          </topics>\n        </" + std::string(what) + ">\n";
}

// Every domain id a deployment may be started on (--domain N overrides the file's).
constexpr const char* kDomains =
    "        <domains>\n          <id_range>\n            <min>0</min>\n            <max>232</max>\n"
    "          </id_range>\n        </domains>\n";

}  // namespace

std::string SecurityIdentity::subject() const {
  return "CN=" + name + ",OU=" + (kind == Kind::kProcess ? "process" : "tool") + ",O=Singularis";
}

std::vector<SecurityGrant> securityGrants(const Deployment& d) {
  std::vector<SecurityGrant> grants;
  for (const ProcessSpec& p : d.processes) {
    SecurityGrant g{processIdentity(p.name), {}, {}};
    // (kTypeTopic: every process describes its topic types to the tools: type_advertisement.hpp.)
    for (const char* t : {kProcessTopic, kHeartbeatTopic, kSwitchReplyTopic, kLoadReplyTopic, kTypeTopic})
      add(g.publish, t);
    if (d.status.enabled) add(g.publish, d.status.topic);
    // (A process hears the other processes' load replies too: runtime/service.cpp.)
    for (const char* t : {kProcessTopic, kHeartbeatTopic, kSwitchRequestTopic, kLoadRequestTopic, kLoadReplyTopic})
      add(g.subscribe, t);
    for (const ComponentSpec& c : p.components)
      for (const PortBinding& b : c.bindings) add(b.direction == PortDirection::kOutput ? g.publish : g.subscribe, b.topic);
    grants.push_back(std::move(g));
  }
  SecurityGrant op{toolIdentity("operator"), {kSwitchRequestTopic, kLoadRequestTopic}, {"*"}};
  grants.push_back(std::move(op));
  grants.push_back({toolIdentity("recorder"), {}, {"*"}});
  // The replayer feeds a deployment what it reads from outside: topics it reads and no process
  // writes, or declared external.
  // (And the type topic: it describes the recorded types to the tools, as a process does, and
  // topic pub, which joins as the replayer, learns the type it writes from it.)
  SecurityGrant rp{toolIdentity("replayer"), {kTypeTopic}, {kTypeTopic}};
  for (const TopicSpec& t : d.topics)
    if (!d.endpoints(t.name, PortDirection::kInput).empty() &&
        (t.external || d.endpoints(t.name, PortDirection::kOutput).empty()))
      add(rp.publish, t.name);
  grants.push_back(std::move(rp));
  return grants;
}

std::string governanceXml() {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- Governance of a Singularis deployment, written by singularis security init. -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n" +
         std::string(kDomains) +
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string permissionsXml(const SecurityGrant& g, const SecurityValidity& v) {
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- Permissions of identity " + g.identity.path() + ", written by singularis security init. -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
      "omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n"
      "    <grant name=\"" + detail::xmlEscape(g.identity.path()) + "\">\n"
      "      <subject_name>" + detail::xmlEscape(g.identity.subject()) + "</subject_name>\n"
      "      <validity>\n"
      "        <not_before>" + v.not_before + "</not_before>\n"
      "        <not_after>" + v.not_after + "</not_after>\n"
      "      </validity>\n"
      "      <allow_rule>\n" + kDomains;
  topics(x, "publish", g.publish);
  topics(x, "subscribe", g.subscribe);
  x += "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x;
}

std::vector<std::pair<std::string, std::string>> securityProperties(const std::string& dir,
                                                                    const SecurityIdentity& identity) {
  const std::string base = "file://" + dir + "/";
  const std::string id = base + identity.path() + "/";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", base + "ca.cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", id + "cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", id + "key.pem"},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", base + "ca.cert.pem"},
      {"dds.sec.access.builtin.Access-Permissions.governance", base + "governance.p7s"},
      {"dds.sec.access.builtin.Access-Permissions.permissions", id + "permissions.p7s"},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace singularis::framework
