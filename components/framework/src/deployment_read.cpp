// Reading a deployment file that has passed the schema into the Deployment model: readModel and
// readScheduling.
#include "singularis/framework/data_paths.hpp"
#include "deployment_external.hpp"
#include "deployment_internal.hpp"
#include "xml_document.hpp"

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace singularis::framework::detail {

namespace {

std::vector<std::string> splitWords(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

double toDouble(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

// The model of the file. The schema has been checked, so every value has the right form.
// A <scheduling> element (of a process or a component; the schema has checked its values).
SchedulingSpec readScheduling(const XmlDocument& doc, const xmlNode* se) {
  SchedulingSpec s;
  s.where = doc.where(se);
  bool has = false;
  const std::string prio = detail::attribute(se, "priority", &has);
  if (has) s.priority = std::atoi(prio.c_str());
  const std::string policy = detail::attribute(se, "policy", &has);
  if (has) s.policy = policy;
  s.policy_given = has;
  for (const std::string& cpu : splitWords(detail::attribute(se, "cpus"))) s.cpus.push_back(std::atoi(cpu.c_str()));
  const std::string lock = detail::attribute(se, "lock_memory");
  s.lock_memory = lock == "true" || lock == "1";
  if (s.lock_memory) {
    const std::string heap = detail::attribute(se, "prefault_heap_mib", &has);
    s.prefault_heap = static_cast<std::size_t>(has ? std::atoi(heap.c_str()) : 64) << 20;
    const std::string stack = detail::attribute(se, "prefault_stack_kib", &has);
    s.prefault_stack = static_cast<std::size_t>(has ? std::atoi(stack.c_str()) : 512) << 10;
  }
  return s;
}

}  // namespace

void readModel(const XmlDocument& doc, Deployment& d) {
  const xmlNode* root = doc.root();
  d.name = detail::attribute(root, "name");
  bool has = false;
  const std::string domain = detail::attribute(root, "domain", &has);
  d.domain = has ? std::atoi(domain.c_str()) : 0;
  d.time_mode = detail::attribute(root, "time_mode") == "realtime" ? TimeMode::kRealtime : TimeMode::kLockstep;
  const std::string duration = detail::attribute(root, "duration", &has);
  if (has) d.duration = toDouble(duration);
  const std::string match = detail::attribute(root, "match_timeout", &has);
  if (has) d.match_timeout = toDouble(match);
  const std::string stop = detail::attribute(root, "stop_timeout", &has);
  if (has) d.stop_timeout = toDouble(stop);

  for (const xmlNode* e : detail::children(root, "profiles")) {
    ProfileFileSpec f;
    f.file = detail::attribute(e, "file");
    f.path = resolveDataPath(d.base_dir, f.file);  // beside the file, else the installation's
    f.where = doc.where(e, "file");
    d.profile_files.push_back(std::move(f));
  }
  for (const xmlNode* e : detail::children(root, "plugin")) {
    PluginSpec p;
    p.library = detail::attribute(e, "library");
    p.where = doc.where(e, "library");
    d.plugins.push_back(std::move(p));
  }
  for (const xmlNode* e : detail::children(root, "plugin_dir")) {
    PluginDirSpec p;
    p.dir = detail::attribute(e, "path");
    p.path = absolutePath(p.dir[0] == '/' ? p.dir : d.base_dir + "/" + p.dir);
    p.where = doc.where(e, "path");
    d.plugin_dirs.push_back(std::move(p));
  }
  for (const xmlNode* e : detail::children(root, "param"))
    d.params.push_back({detail::attribute(e, "name"), detail::attribute(e, "value"), doc.where(e), doc.where(e, "value")});
  for (const xmlNode* e : detail::children(root, "topic")) {
    TopicSpec t;
    t.name = detail::attribute(e, "name");
    t.type = detail::attribute(e, "type");
    const std::string command = detail::attribute(e, "command");
    t.command = command == "true" || command == "1";
    const std::string external = detail::attribute(e, "external");
    t.external = external == "true" || external == "1";
    t.where = doc.where(e);
    d.topics.push_back(std::move(t));
  }
  detail::readExternals(doc, d);
  for (const xmlNode* e : detail::children(root, "liveliness")) {
    const std::string lease = detail::attribute(e, "lease", &has);
    if (has) d.liveliness.lease = toDouble(lease);
    d.liveliness.where = doc.where(e, "lease");
  }
  for (const xmlNode* e : detail::children(root, "security")) {
    d.security.enabled = true;
    d.security.keystore = detail::attribute(e, "keystore");
    d.security.path = d.security.keystore[0] == '/' ? d.security.keystore : d.base_dir + "/" + d.security.keystore;
    d.security.where = doc.where(e, "keystore");
  }
  for (const xmlNode* e : detail::children(root, "status")) {
    d.status.enabled = true;
    const std::string topic = detail::attribute(e, "topic", &has);
    if (has) d.status.topic = topic;
    const std::string period = detail::attribute(e, "period", &has);
    if (has) d.status.period = toDouble(period);
    d.status.period_where = has ? doc.where(e, "period") : doc.where(e, "qos");
    d.status.qos = detail::attribute(e, "qos");
    d.status.where = doc.where(e, "qos");
  }
  for (const xmlNode* e : detail::children(root, "budget")) {
    BudgetSpec b;
    b.component = detail::attribute(e, "component");
    b.counter = detail::attribute(e, "counter");
    b.per = detail::attribute(e, "per");
    b.max = toDouble(detail::attribute(e, "max"));
    b.where = doc.where(e);
    d.budgets.push_back(std::move(b));
  }
  for (const xmlNode* pe : detail::children(root, "process")) {
    ProcessSpec p;
    p.name = detail::attribute(pe, "name");
    p.participant_profile = detail::attribute(pe, "participant_profile");
    {
      bool has_executor = false;
      const std::string e = detail::attribute(pe, "executor", &has_executor);
      if (has_executor) p.executor = e;
    }
    p.where = doc.where(pe);
    p.profile_where = doc.where(pe, "participant_profile");
    for (const xmlNode* se : detail::children(pe, "scheduling")) p.scheduling = readScheduling(doc, se);
    for (const xmlNode* ce : detail::children(pe, "component")) {
      ComponentSpec c;
      c.type = detail::attribute(ce, "type");
      c.name = detail::attribute(ce, "name");
      c.group = detail::attribute(ce, "group");
      c.start_active = detail::attribute(ce, "state") != "inactive";
      c.where = doc.where(ce);
      c.type_where = doc.where(ce, "type");
      for (const xmlNode* te : detail::children(ce, "trigger")) {
        TriggerSpec& t = c.trigger;
        t.where = doc.where(te);
        const std::string period = detail::attribute(te, "period", &has);
        const bool has_period = has;
        const std::string inputs = detail::attribute(te, "inputs", &has);
        t.kind = has && !has_period ? TriggerSpec::Kind::kData : TriggerSpec::Kind::kPeriodic;
        if (has_period) t.period = toDouble(period);
        t.inputs = splitWords(inputs);
        const std::string deadline = detail::attribute(te, "deadline", &has);
        if (has) t.deadline = toDouble(deadline);
      }
      for (const xmlNode* se : detail::children(ce, "scheduling")) c.scheduling = readScheduling(doc, se);
      for (const xmlNode* ke : detail::children(ce)) {
        if (detail::isElement(ke, "param")) {
          c.params.push_back(
              {detail::attribute(ke, "name"), detail::attribute(ke, "value"), doc.where(ke), doc.where(ke, "value")});
        } else if (detail::isElement(ke, "input") || detail::isElement(ke, "output")) {
          PortBinding b;
          b.direction = detail::isElement(ke, "input") ? PortDirection::kInput : PortDirection::kOutput;
          b.port = detail::attribute(ke, "port");
          b.topic = detail::attribute(ke, "topic");
          b.qos = detail::attribute(ke, "qos");
          b.where = doc.where(ke);
          b.topic_where = doc.where(ke, "topic");
          b.qos_where = doc.where(ke, "qos");
          c.bindings.push_back(std::move(b));
        }
      }
      p.components.push_back(std::move(c));
    }
    d.processes.push_back(std::move(p));
  }
}

}  // namespace singularis::framework::detail
