#include "singularis/framework/plugin_manifest.hpp"

#include "json_reader.hpp"
#include "singularis/framework/data_paths.hpp"
#include "singularis/framework/sha256.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>

namespace singularis::framework {
namespace {

using detail::JsonValue;
using Type = JsonValue::Type;

bool isTypeName(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-')) return false;
  return true;
}

// The reading of one manifest: every error names the file, the line and the field.
class Reader {
 public:
  explicit Reader(const std::string& file) : file_(file) {}

  [[noreturn]] void fail(int line, const std::string& field, const std::string& what) const {
    throw PluginManifestError(file_ + ":" + std::to_string(line) + ": field '" + field + "': " + what);
  }

  // An object's members, each read once; unknown() reports the first one not read.
  class Object {
   public:
    Object(const Reader& r, const JsonValue& v, std::string path) : r_(r), v_(v), path_(std::move(path)) {
      if (v.type != Type::kObject) r_.fail(v.line, path_.empty() ? "(document)" : path_, "expected an object, got " + std::string(detail::describe(v.type)));
    }
    std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    const JsonValue& need(const std::string& key, Type type) {
      known_.insert(key);
      const JsonValue* m = v_.find(key);
      if (m == nullptr) r_.fail(v_.line, field(key), "missing");
      if (m->type != type)
        r_.fail(m->line, field(key), std::string("expected ") + detail::describe(type) + ", got " + detail::describe(m->type));
      return *m;
    }
    const JsonValue* maybeNumber(const std::string& key) {
      known_.insert(key);
      const JsonValue* m = v_.find(key);
      if (m == nullptr) r_.fail(v_.line, field(key), "missing (null for none)");
      if (m->type == Type::kNull) return nullptr;
      if (m->type != Type::kNumber) r_.fail(m->line, field(key), std::string("expected a number or null, got ") + detail::describe(m->type));
      return m;
    }
    std::string str(const std::string& key) { return need(key, Type::kString).text; }
    bool boolean(const std::string& key) { return need(key, Type::kBool).boolean; }
    std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
      const JsonValue& m = need(key, Type::kNumber);
      if (!m.integer) r_.fail(m.line, field(key), "expected an integer");
      if (m.int_value < lo || m.int_value > hi)
        r_.fail(m.line, field(key), std::to_string(m.int_value) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return m.int_value;
    }
    void noOthers() const {
      for (const auto& [k, m] : v_.members)
        if (known_.count(k) == 0) {
          std::string names;
          for (const std::string& n : known_) names += (names.empty() ? "" : ", ") + n;
          r_.fail(m.line, field(k), "unknown field (the fields here: " + names + ")");
        }
    }
    int line() const { return v_.line; }
    int lineOf(const std::string& key) const { return v_.find(key) ? v_.find(key)->line : v_.line; }

   private:
    const Reader& r_;
    const JsonValue& v_;
    std::string path_;
    std::set<std::string> known_;
  };

  PluginManifest read(const std::string& text) {
    JsonValue doc;
    try {
      doc = detail::parseJson(text);
    } catch (const detail::JsonSyntaxError& e) {
      throw PluginManifestError(file_ + ":" + std::to_string(e.line()) + ":" + std::to_string(e.column()) +
                                ": malformed JSON: " + e.what());
    }
    PluginManifest m;
    m.file = file_;
    Object o(*this, doc, "");
    const std::int64_t format = o.integer("singularis_plugin_manifest", 0, 1 << 30);
    if (format != kPluginManifestFormat)
      fail(o.lineOf("singularis_plugin_manifest"), "singularis_plugin_manifest",
           "format " + std::to_string(format) + ", this framework reads format " + std::to_string(kPluginManifestFormat));
    m.library = o.str("library");
    m.sha256 = o.str("sha256");
    m.sha256_line = o.lineOf("sha256");
    if (!isSha256Hex(m.sha256)) fail(m.sha256_line, "sha256", "'" + m.sha256 + "' is not a SHA-256 digest (64 digits 0-9a-f)");
    m.abi_version = static_cast<int>(o.integer("abi_version", -(std::int64_t{1} << 31), (std::int64_t{1} << 31) - 1));
    const JsonValue& types = o.need("topic_types", Type::kArray);
    for (std::size_t i = 0; i < types.items.size(); ++i) m.topic_types.push_back(topicType(types.items[i], "topic_types[" + std::to_string(i) + "]", m));
    const JsonValue& comps = o.need("component_types", Type::kArray);
    std::set<std::string> names;
    for (std::size_t i = 0; i < comps.items.size(); ++i) {
      const std::string path = "component_types[" + std::to_string(i) + "]";
      m.components.push_back(component(comps.items[i], path, m));
      if (!names.insert(m.components.back().type).second)
        fail(comps.items[i].line, path + ".type", "component type '" + m.components.back().type + "' appears twice");
    }
    o.noOthers();
    return m;
  }

 private:
  ManifestTopicType topicType(const JsonValue& v, const std::string& path, const PluginManifest& m) {
    Object o(*this, v, path);
    ManifestTopicType t;
    t.name = o.str("name");
    if (!isTypeName(t.name)) fail(o.lineOf("name"), o.field("name"), "'" + t.name + "' is not a type name");
    t.dds_name = o.str("dds_name");
    if (t.dds_name.empty()) fail(o.lineOf("dds_name"), o.field("dds_name"), "empty");
    for (const ManifestTopicType& other : m.topic_types)
      if (other.dds_name == t.dds_name || other.name == t.name)
        fail(v.line, path, "topic type '" + t.name + "' (" + t.dds_name + ") appears twice");
    t.registered = o.boolean("registered");
    t.bounded = o.boolean("bounded");
    t.sample_size = static_cast<std::uint64_t>(o.integer("sample_size", 1, std::int64_t{1} << 32));
    t.max_serialized_size = static_cast<std::uint32_t>(o.integer("max_serialized_size", 1, 0xFFFFFFFFll));
    t.idl = o.str("idl");
    if (t.idl.empty()) fail(o.lineOf("idl"), o.field("idl"), "empty (a topic type carries its IDL text)");
    o.noOthers();
    return t;
  }

  static bool knownType(const std::string& dds_name, const PluginManifest& m) {
    for (const TopicType* t : builtinTopicTypes())
      if (t->dds_name == dds_name) return true;
    for (const ManifestTopicType& t : m.topic_types)
      if (t.dds_name == dds_name) return true;
    return false;
  }

  ManifestComponent component(const JsonValue& v, const std::string& path, const PluginManifest& m) {
    Object o(*this, v, path);
    ManifestComponent c;
    c.type = o.str("type");
    if (!isTypeName(c.type)) fail(o.lineOf("type"), o.field("type"), "'" + c.type + "' is not a component type name");
    c.description = o.str("description");
    const JsonValue& ports = o.need("ports", Type::kArray);
    std::set<std::string> port_names;
    for (std::size_t i = 0; i < ports.items.size(); ++i) {
      const std::string pp = o.field("ports[" + std::to_string(i) + "]");
      Object p(*this, ports.items[i], pp);
      ManifestPort port;
      port.name = p.str("name");
      if (!isIdentifier(port.name)) fail(p.lineOf("name"), p.field("name"), "'" + port.name + "' is not an identifier");
      if (!port_names.insert(port.name).second) fail(p.lineOf("name"), p.field("name"), "port '" + port.name + "' appears twice");
      port.description = p.str("description");
      const std::string dir = p.str("direction");
      if (dir != "input" && dir != "output") fail(p.lineOf("direction"), p.field("direction"), "'" + dir + "' is not one of input|output");
      port.direction = dir == "input" ? PortDirection::kInput : PortDirection::kOutput;
      port.type = p.str("type");
      if (!knownType(port.type, m))
        fail(p.lineOf("type"), p.field("type"), "'" + port.type + "' is neither a built-in topic type nor one of the manifest's topic_types");
      port.options.optional = p.boolean("optional");
      port.options.command = p.boolean("command");
      port.options.depth = static_cast<int>(p.integer("depth", 0, 1 << 16));
      port.options.lossless = p.boolean("lossless");
      p.noOthers();
      c.ports.push_back(std::move(port));
    }
    const JsonValue& params = o.need("parameters", Type::kArray);
    std::set<std::string> param_names;
    for (std::size_t i = 0; i < params.items.size(); ++i) {
      c.parameters.push_back(parameter(params.items[i], o.field("parameters[" + std::to_string(i) + "]")));
      if (!param_names.insert(c.parameters.back().name).second)
        fail(params.items[i].line, o.field("parameters[" + std::to_string(i) + "].name"),
             "parameter '" + c.parameters.back().name + "' appears twice");
    }
    const JsonValue& counters = o.need("counters", Type::kArray);
    std::set<std::string> counter_names;
    for (std::size_t i = 0; i < counters.items.size(); ++i) {
      Object k(*this, counters.items[i], o.field("counters[" + std::to_string(i) + "]"));
      CounterSpec spec{k.str("name"), k.str("description")};
      if (!isIdentifier(spec.name)) fail(k.lineOf("name"), k.field("name"), "'" + spec.name + "' is not an identifier");
      if (!counter_names.insert(spec.name).second) fail(k.lineOf("name"), k.field("name"), "counter '" + spec.name + "' appears twice");
      k.noOthers();
      c.counters.push_back(std::move(spec));
    }
    o.noOthers();
    return c;
  }

  ManifestParameter parameter(const JsonValue& v, const std::string& path) {
    Object o(*this, v, path);
    ManifestParameter p;
    p.name = o.str("name");
    if (!isIdentifier(p.name)) fail(o.lineOf("name"), o.field("name"), "'" + p.name + "' is not an identifier");
    p.description = o.str("description");
    const std::string kind = o.str("kind");
    const ParameterKind kinds[] = {ParameterKind::kDouble, ParameterKind::kInt, ParameterKind::kBool, ParameterKind::kString,
                                   ParameterKind::kEnum};
    bool found = false;
    for (ParameterKind k : kinds)
      if (kind == toString(k)) {
        p.kind = k;
        found = true;
      }
    if (!found) fail(o.lineOf("kind"), o.field("kind"), "'" + kind + "' is not one of double|int|bool|string|enum");
    p.required = o.boolean("required");
    p.deployment_wide = o.boolean("deployment_wide");
    const std::string role = o.str("role");
    if (role == toString(ParameterRole::kNone))
      p.role = ParameterRole::kNone;
    else if (role == toString(ParameterRole::kResultFile))
      p.role = ParameterRole::kResultFile;
    else
      fail(o.lineOf("role"), o.field("role"), "'" + role + "' is not one of none|result file");
    if (p.role != ParameterRole::kNone && (p.kind != ParameterKind::kString || p.required))
      fail(o.lineOf("role"), o.field("role"), "only a string parameter with a default has a role");
    const bool numeric = p.kind == ParameterKind::kDouble || p.kind == ParameterKind::kInt;
    for (const char* end : {"min", "max"}) {
      const JsonValue* n = o.maybeNumber(end);
      if (n == nullptr) continue;
      if (!numeric) fail(n->line, o.field(end), std::string("a ") + toString(p.kind) + " parameter has no range (expected null)");
      if (p.kind == ParameterKind::kInt && (!n->integer || n->int_value < INT32_MIN || n->int_value > INT32_MAX))
        fail(n->line, o.field(end), "expected an integer that fits an int");
      (std::strcmp(end, "min") == 0 ? p.min : p.max) = n->number;
    }
    p.min_exclusive = o.boolean("min_exclusive");
    p.max_exclusive = o.boolean("max_exclusive");
    const JsonValue& choices = o.need("choices", Type::kArray);
    for (const JsonValue& ch : choices.items) {
      if (ch.type != Type::kString) fail(ch.line, o.field("choices"), std::string("expected strings, got ") + detail::describe(ch.type));
      p.choices.push_back(ch.text);
    }
    if ((p.kind == ParameterKind::kEnum) != !p.choices.empty())
      fail(choices.line, o.field("choices"), p.kind == ParameterKind::kEnum ? "an enum parameter needs its choices" : "only an enum parameter has choices");
    p.default_text = o.str("default");
    p.default_in_data = o.boolean("default_in_data");
    if (p.default_in_data && (p.kind != ParameterKind::kString || p.required || p.default_text.empty() ||
                              p.default_text[0] == '/'))
      fail(o.lineOf("default_in_data"), o.field("default_in_data"),
           "only the default of a string parameter, a relative path, lies in the data directory");
    const int def_line = o.lineOf("default");
    if (p.required) {
      if (!p.default_text.empty()) fail(def_line, o.field("default"), "a required parameter has no default (expected \"\")");
      if (p.kind == ParameterKind::kEnum) fail(o.lineOf("required"), o.field("required"), "an enum parameter cannot be required");
    } else {
      std::string why;
      if (!defaultFits(p, why)) fail(def_line, o.field("default"), why);
    }
    o.noOthers();
    return p;
  }

  static bool defaultFits(const ManifestParameter& p, std::string& why) {
    const std::string& t = p.default_text;
    double v = 0.0;
    switch (p.kind) {
      case ParameterKind::kDouble:
      case ParameterKind::kInt: {
        char* end = nullptr;
        errno = 0;
        if (p.kind == ParameterKind::kDouble) {
          v = std::strtod(t.c_str(), &end);
          if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v)) {
            why = "'" + t + "' is not a finite number";
            return false;
          }
        } else {
          const long long i = std::strtoll(t.c_str(), &end, 10);
          if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE || i < INT32_MIN || i > INT32_MAX) {
            why = "'" + t + "' is not an int";
            return false;
          }
          v = static_cast<double>(i);
        }
        const bool below = p.min && (p.min_exclusive ? !(v > *p.min) : !(v >= *p.min));
        const bool above = p.max && (p.max_exclusive ? !(v < *p.max) : !(v <= *p.max));
        if (below || above) {
          why = "'" + t + "' is outside the parameter's range";
          return false;
        }
        return true;
      }
      case ParameterKind::kBool:
        if (t == "true" || t == "false") return true;
        why = "'" + t + "' is not true or false";
        return false;
      case ParameterKind::kEnum:
        for (const std::string& c : p.choices)
          if (c == t) return true;
        why = "'" + t + "' is not one of the choices";
        return false;
      case ParameterKind::kString:
        return true;
    }
    return false;
  }

  std::string file_;
};

nlohmann::ordered_json numberOrNull(const std::optional<double>& v, ParameterKind kind) {
  if (!v) return nullptr;
  if (kind == ParameterKind::kInt) return static_cast<std::int64_t>(*v);
  return *v;
}

template <class T>
void rangeOf(const ParameterBase& base, ManifestParameter& p) {
  const auto* typed = dynamic_cast<const Parameter<T>*>(&base);
  if (typed == nullptr) return;
  const Range<T>& r = typed->range();
  if (r.min) p.min = static_cast<double>(*r.min);
  if (r.max) p.max = static_cast<double>(*r.max);
  p.min_exclusive = r.min_exclusive;
  p.max_exclusive = r.max_exclusive;
}

}  // namespace

std::string pluginManifestPath(const std::string& library) { return library + ".manifest.json"; }

PluginManifest parsePluginManifest(const std::string& text, const std::string& file) { return Reader(file).read(text); }

PluginManifest readPluginManifest(const std::string& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0)
    throw PluginManifestError(file + ": " + (errno == ENOENT ? std::string("no manifest (the library has none beside it: "
                                                                          "rebuild or reinstall it)")
                                                            : std::string("cannot be opened: ") + std::strerror(errno)));
  const std::unique_ptr<int, void (*)(int*)> closer(new int(fd), [](int* p) {
    ::close(*p);
    delete p;
  });
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw PluginManifestError(file + ": cannot be read: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw PluginManifestError(file + ": not a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > kMaxPluginManifestBytes)
    throw PluginManifestError(file + ": " + std::to_string(st.st_size) + " bytes, more than the " +
                              std::to_string(kMaxPluginManifestBytes) + " a manifest may have");
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t have = 0;
  while (have < text.size()) {
    const ssize_t got = ::pread(fd, text.data() + have, text.size() - have, static_cast<off_t>(have));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw PluginManifestError(file + ": cannot be read: " + std::strerror(errno));
    if (got == 0) break;
    have += static_cast<std::size_t>(got);
  }
  text.resize(have);
  return parsePluginManifest(text, file);
}

PluginManifest manifestOf(const ComponentRegistry& registry, const std::string& library, const std::string& sha256) {
  PluginManifest m;
  m.library = library.substr(library.rfind('/') + 1);
  m.sha256 = sha256;
  m.abi_version = kPluginAbiVersion;
  const auto& builtin = builtinTopicTypes();
  auto isBuiltin = [&](const TopicType* t) {
    for (const TopicType* b : builtin)
      if (b->dds_name == t->dds_name) return true;
    return false;
  };
  auto addType = [&](const TopicType& t, bool registered) {
    for (ManifestTopicType& have : m.topic_types)
      if (have.dds_name == t.dds_name) {
        have.registered = have.registered || registered;
        return;
      }
    m.topic_types.push_back({t.name, t.dds_name, t.idl, registered, t.bounded, t.sample_size, t.max_serialized_size});
  };
  for (const TopicType* t : registry.topicTypes())
    if (!isBuiltin(t)) addType(*t, true);
  for (const std::string& name : registry.typeNames()) {
    const ComponentRegistry::Entry& e = *registry.find(name);
    if (e.library != library) continue;
    const std::unique_ptr<Component> c = e.make();
    ManifestComponent mc{e.type, e.description, {}, {}, c->declaredCounters()};
    for (const PortBase* p : c->ports()) {
      mc.ports.push_back({p->name(), p->description(), p->direction(), p->type().dds_name, p->options()});
      if (!isBuiltin(&p->type())) addType(p->type(), false);
    }
    for (const ParameterBase* p : c->parameters()) {
      ManifestParameter mp;
      mp.name = p->name();
      mp.description = p->description();
      mp.kind = p->kind();
      mp.role = p->role();
      mp.required = p->required();
      mp.deployment_wide = p->deploymentWide();
      mp.default_text = p->defaultText();
      // A default under the installation's data directory (the robot's URDF) depends on where the
      // tree is: written relative to it.
      if (const std::string data = installedDataDirectory();
          mp.kind == ParameterKind::kString && !data.empty() && mp.default_text.rfind(data + "/", 0) == 0) {
        mp.default_text = mp.default_text.substr(data.size() + 1);
        mp.default_in_data = true;
      }
      mp.choices = p->choices();
      rangeOf<double>(*p, mp);
      rangeOf<int>(*p, mp);
      for (const std::optional<double>& end : {mp.min, mp.max})
        if (end && !std::isfinite(*end))
          throw PluginError("component type '" + e.type + "' parameter '" + mp.name +
                            "': a range end that is not finite cannot be written in a manifest");
      mc.parameters.push_back(std::move(mp));
    }
    m.components.push_back(std::move(mc));
  }
  return m;
}

std::string manifestText(const PluginManifest& m) {
  using json = nlohmann::ordered_json;
  json types = json::array(), comps = json::array();
  for (const ManifestTopicType& t : m.topic_types)
    types.push_back({{"name", t.name},
                     {"dds_name", t.dds_name},
                     {"registered", t.registered},
                     {"bounded", t.bounded},
                     {"sample_size", t.sample_size},
                     {"max_serialized_size", t.max_serialized_size},
                     {"idl", t.idl}});
  for (const ManifestComponent& c : m.components) {
    json ports = json::array(), params = json::array(), counters = json::array();
    for (const ManifestPort& p : c.ports)
      ports.push_back({{"name", p.name},
                       {"direction", toString(p.direction)},
                       {"type", p.type},
                       {"description", p.description},
                       {"optional", p.options.optional},
                       {"command", p.options.command},
                       {"depth", p.options.depth},
                       {"lossless", p.options.lossless}});
    for (const ManifestParameter& p : c.parameters)
      params.push_back({{"name", p.name},
                        {"kind", toString(p.kind)},
                        {"description", p.description},
                        {"required", p.required},
                        {"default", p.default_text},
                        {"default_in_data", p.default_in_data},
                        {"deployment_wide", p.deployment_wide},
                        {"role", toString(p.role)},
                        {"min", numberOrNull(p.min, p.kind)},
                        {"max", numberOrNull(p.max, p.kind)},
                        {"min_exclusive", p.min_exclusive},
                        {"max_exclusive", p.max_exclusive},
                        {"choices", p.choices}});
    for (const CounterSpec& k : c.counters) counters.push_back({{"name", k.name}, {"description", k.description}});
    comps.push_back({{"type", c.type},
                     {"description", c.description},
                     {"ports", ports},
                     {"parameters", params},
                     {"counters", counters}});
  }
  const json doc = {{"singularis_plugin_manifest", m.format},
                    {"library", m.library},
                    {"sha256", m.sha256},
                    {"abi_version", m.abi_version},
                    {"component_types", comps},
                    {"topic_types", types}};
  return doc.dump(2) + "\n";
}

}  // namespace singularis::framework
