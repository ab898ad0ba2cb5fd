// The plugin manifest: SHA-256 against FIPS 180-4 vectors and sha256sum; the JSON reader's
// positions and refusals; the manifest the build wrote for a real plugin (its digest is
// sha256sum's, it reads back to the same text, and the components described from it declare what
// the loaded library's declare); bad manifests, each refused with one message naming file, line
// and field; and the registry refusing a library whose bytes changed after its manifest was made,
// one with a forged note and no manifest, and one its group may write. The forged library's
// constructor writes a marker file: it must never appear.
#include "json_reader.hpp"
#include "singularis/framework/plugin_manifest.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/sha256.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <link.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace singularis::framework;

const std::string kGenuine = PGTEST_GENUINE;
const std::string kForged = PGTEST_FORGED;
const std::string kWork = std::string(PGTEST_WORK_DIR) + "/manifest_tests";

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string writeFile(const std::string& name, const std::string& bytes, mode_t mode = 0644) {
  ::mkdir(kWork.c_str(), 0755);
  const std::string path = kWork + "/" + name;
  ::unlink(path.c_str());
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  ::chmod(path.c_str(), mode);
  return path;
}

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// sha256sum's digest of a file: the independent reference.
std::string sha256sum(const std::string& path) {
  const std::string cmd = "sha256sum '" + path + "'";
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  char buf[256] = {};
  if (!p || std::fgets(buf, sizeof buf, p.get()) == nullptr) return "(sha256sum failed)";
  return std::string(buf).substr(0, 64);
}

TEST(Sha256, KnownVectors) {
  // FIPS 180-4 / NIST CSRC examples.
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Fed in pieces, the same.
  Sha256 h;
  for (int i = 0; i < 1000; ++i) h.update(std::string(1000, 'a').data(), 1000);
  EXPECT_EQ(h.hex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_TRUE(isSha256Hex(sha256Hex("x")));
  EXPECT_FALSE(isSha256Hex("ABCDEF"));
  EXPECT_FALSE(isSha256Hex(std::string(64, 'g')));
}

TEST(Sha256, OfAFileAgreesWithSha256sum) {
  const int fd = ::open(kGenuine.c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::lseek(fd, 100, SEEK_SET), 100);  // the descriptor's offset does not matter
  std::string why;
  const std::string d = sha256OfDescriptor(fd, why);
  ::close(fd);
  EXPECT_EQ(why, "");
  EXPECT_EQ(d, sha256sum(kGenuine));
  EXPECT_GT(bytesOf(kGenuine).size(), 65536u);  // more than one read of the hasher
}

TEST(JsonReader, ValuesAndWhereTheyAre) {
  const detail::JsonValue v = detail::parseJson("{\n  \"a\": [1, -2.5e3, true, null],\n  \"b\": \"x\\u00e9\\ud83d\\ude00\\n\"\n}");
  ASSERT_EQ(v.type, detail::JsonValue::Type::kObject);
  const detail::JsonValue* a = v.find("a");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->line, 2);
  EXPECT_EQ(a->column, 8);
  ASSERT_EQ(a->items.size(), 4u);
  EXPECT_TRUE(a->items[0].integer);
  EXPECT_EQ(a->items[0].int_value, 1);
  EXPECT_FALSE(a->items[1].integer);
  EXPECT_DOUBLE_EQ(a->items[1].number, -2500.0);
  EXPECT_TRUE(a->items[2].boolean);
  EXPECT_EQ(a->items[3].type, detail::JsonValue::Type::kNull);
  EXPECT_EQ(v.find("b")->text, "x\xc3\xa9\xf0\x9f\x98\x80\n");
  EXPECT_EQ(v.find("b")->line, 3);
}

TEST(JsonReader, MalformedTextIsRefusedWithLineAndColumn) {
  struct Case {
    std::string text;
    int line, column;
    std::string what;
  };
  const std::vector<Case> cases = {
      {"", 1, 1, "expected a value, found the end of the document"},
      {"{\"a\": 1,}", 1, 9, "expected a key (a string) in an object"},
      {"{\"a\": 1 \"b\": 2}", 1, 9, "expected ',' or '}' after a member of an object"},
      {"{\"a\": 1, \"a\": 2}", 1, 13, "a key appears twice in one object: 'a'"},
      {"[01]", 1, 3, "a number with a leading zero"},
      {"[1.]", 1, 4, "expected a digit after the decimal point"},
      {"\"tab\there\"", 1, 5, "a control character inside a string (write it as an escape)"},
      {"\"\\x\"", 1, 4, "an unknown escape '\\x' in a string"},
      {"\"\\ud83d\"", 1, 8, "a UTF-16 high surrogate without its low surrogate"},
      {"[1e999]", 1, 7, "a number too large for a double: 1e999"},
      {"{\n\n  \"a\": tru }", 3, 8, "expected a value (an object, array, string, number, true, false or null)"},
      {"[1] [2]", 1, 5, "expected the end of the document after its value"},
      {"\"open", 1, 6, "a string is not closed (expected '\"')"},
  };
  for (const Case& c : cases) {
    try {
      detail::parseJson(c.text);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const detail::JsonSyntaxError& e) {
      EXPECT_EQ(e.what(), c.what) << c.text;
      EXPECT_EQ(e.line(), c.line) << c.text;
      EXPECT_EQ(e.column(), c.column) << c.text;
    }
  }
}

TEST(JsonReader, DeepNestingIsRefusedNotRecursedInto) {
  try {
    detail::parseJson(std::string(1000000, '['));
    FAIL();
  } catch (const detail::JsonSyntaxError& e) {
    EXPECT_EQ(std::string(e.what()), "nested deeper than 32 arrays and objects");
    EXPECT_EQ(e.column(), 33);
  }
}

// A small valid manifest, one field a line where the cases below change it.
std::string smallManifest() {
  return std::string(R"({
  "singularis_plugin_manifest": 1,
  "library": "libx.so",
  "sha256": ")") + sha256Hex("x") + R"(",
  "abi_version": )" + std::to_string(kPluginAbiVersion) + R"(,
  "component_types": [
    {
      "type": "thing",
      "description": "a thing",
      "ports": [
        {"name": "out", "direction": "output", "type": ")" + TopicTraits<singularis::msg::ComponentStatus>::type().dds_name +
         R"(", "description": "d", "optional": false, "command": false, "depth": 0, "lossless": false}
      ],
      "parameters": [
        {"name": "gain", "kind": "double", "description": "g", "required": false, "default": "2", "default_in_data": false, "deployment_wide": false, "role": "none", "min": -10, "max": 10, "min_exclusive": false, "max_exclusive": false, "choices": []}
      ],
      "counters": [{"name": "hits", "description": "h"}]
    }
  ],
  "topic_types": []
}
)";
}

std::string refusal(const std::string& text) {
  try {
    parsePluginManifest(text, "M");
  } catch (const PluginManifestError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(PluginManifest, ASmallOneReads) {
  const PluginManifest m = parsePluginManifest(smallManifest(), "M");
  ASSERT_EQ(m.components.size(), 1u);
  EXPECT_EQ(m.sha256_line, 4);
  const ManifestComponent& c = m.components[0];
  EXPECT_EQ(c.type, "thing");
  ASSERT_EQ(c.ports.size(), 1u);
  EXPECT_EQ(c.ports[0].direction, PortDirection::kOutput);
  ASSERT_EQ(c.parameters.size(), 1u);
  EXPECT_EQ(*c.parameters[0].min, -10.0);
  EXPECT_EQ(c.parameters[0].default_text, "2");
  ASSERT_EQ(c.counters.size(), 1u);
  EXPECT_EQ(c.counters[0].name, "hits");
  // Written and read again: the same text.
  EXPECT_EQ(manifestText(parsePluginManifest(manifestText(m), "M")), manifestText(m));
}

TEST(PluginManifest, BadOnesNameFileLineAndField) {
  const std::string good = smallManifest();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? t : t.replace(at, from.size(), to);
  };
  const std::string p = "component_types[0].ports[0].";
  const std::string q = "component_types[0].parameters[0].";
  EXPECT_EQ(refusal(with("\"type\": \"thing\"", "\"type\": 7")),
            "M:8: field 'component_types[0].type': expected a string, got a number");
  EXPECT_EQ(refusal(with(", \"lossless\": false}", "}")), "M:11: field '" + p + "lossless': missing");
  EXPECT_EQ(refusal(with("\"output\"", "\"sideways\"")),
            "M:11: field '" + p + "direction': 'sideways' is not one of input|output");
  EXPECT_EQ(refusal(with("\"depth\": 0", "\"depth\": -1")), "M:11: field '" + p + "depth': -1 is out of range [0, 65536]");
  EXPECT_EQ(refusal(with("singularis::msg::ComponentStatus", "singularis::msg::Nope")),
            "M:11: field '" + p + "type': 'singularis::msg::Nope' is neither a built-in topic type nor one of the "
            "manifest's topic_types");
  EXPECT_EQ(refusal(with("\"default\": \"2\"", "\"default\": \"20\"")),
            "M:14: field '" + q + "default': '20' is outside the parameter's range");
  EXPECT_EQ(refusal(with("\"min\": -10", "\"min\": \"low\"")),
            "M:14: field '" + q + "min': expected a number or null, got a string");
  EXPECT_EQ(refusal(with("\"kind\": \"double\"", "\"kind\": \"float\"")),
            "M:14: field '" + q + "kind': 'float' is not one of double|int|bool|string|enum");
  EXPECT_EQ(refusal(with("\"counters\": [", "\"colour\": \"red\", \"counters\": [")).rfind(
                "M:16: field 'component_types[0].colour': unknown field (the fields here: ", 0),
            0u);
  const std::string digest = refusal(with("\"sha256\": \"", "\"sha256\": \"zz"));
  EXPECT_EQ(digest.rfind("M:4: field 'sha256': 'zz" + sha256Hex("x") + "' is not a SHA-256 digest", 0), 0u) << digest;
  EXPECT_EQ(refusal(with("\"singularis_plugin_manifest\": 1", "\"singularis_plugin_manifest\": 2")),
            "M:2: field 'singularis_plugin_manifest': format 2, this framework reads format 1");
  EXPECT_EQ(refusal(with("\"library\": \"libx.so\",", "\"library\": \"libx.so\", \"library\": \"y\",")),
            "M:3:34: malformed JSON: a key appears twice in one object: 'library'");
  EXPECT_EQ(refusal(good.substr(0, good.size() - 2)), "M:20:1: malformed JSON: expected ',' or '}' after a member of an object");
  EXPECT_EQ(refusal("[]"), "M:1: field '(document)': expected an object, got an array");
  EXPECT_EQ(refusal(with("\"topic_types\": []", "\"topic_types\": {}")),
            "M:19: field 'topic_types': expected an array, got an object");
}

TEST(PluginManifest, FilesThatCannotBeManifestsAreRefusedUnread) {
  // Sparse: no disk space used.
  const std::string huge = writeFile("huge.manifest.json", "{");
  ASSERT_EQ(::truncate(huge.c_str(), static_cast<off_t>(kMaxPluginManifestBytes + 1)), 0);
  auto refused = [](const std::string& file) {
    try {
      readPluginManifest(file);
    } catch (const PluginManifestError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(refused(huge), huge + ": " + std::to_string(kMaxPluginManifestBytes + 1) + " bytes, more than the " +
                               std::to_string(kMaxPluginManifestBytes) + " a manifest may have");
  EXPECT_EQ(refused("/dev/zero"), "/dev/zero: not a regular file");
  EXPECT_EQ(refused(kWork), kWork + ": not a regular file");
  EXPECT_EQ(refused(kWork + "/none.json"),
            kWork + "/none.json: no manifest (the library has none beside it: rebuild or reinstall it)");
  ::unlink(huge.c_str());
}

TEST(PluginManifest, TheBuildWroteTheGenuinePluginsOne) {
  const std::string file = pluginManifestPath(kGenuine);
  EXPECT_EQ(file, kGenuine + ".manifest.json");
  const PluginManifest m = readPluginManifest(file);
  EXPECT_EQ(m.sha256, sha256sum(kGenuine));
  EXPECT_EQ(m.abi_version, kPluginAbiVersion);
  EXPECT_EQ(m.library, "libsingularis_test_toys.so");
  std::vector<std::string> types;
  for (const ManifestComponent& c : m.components) types.push_back(c.type);
  EXPECT_EQ(types, (std::vector<std::string>{"toy_counter", "toy_fail", "toy_logger", "toy_scale"}));
  // The types its ports use (the robot application's) are in it, as registered.
  bool joint_state = false;
  for (const ManifestTopicType& t : m.topic_types) joint_state = joint_state || (t.name == "JointState" && t.registered);
  EXPECT_TRUE(joint_state);
  EXPECT_EQ(manifestText(m), bytesOf(file));
}

// What a component declares, in words: what a described component must share with the loaded one.
std::string declarations(const Component& c) {
  std::ostringstream o;
  for (const PortBase* p : c.ports())
    o << p->name() << " " << toString(p->direction()) << " " << p->type().name << " " << p->type().dds_name << " "
      << p->type().bounded << " " << p->options().optional << p->options().command << p->options().depth
      << p->options().lossless << " " << p->description() << "\n";
  for (const ParameterBase* p : c.parameters()) {
    o << p->name() << " " << toString(p->kind()) << " " << p->required() << " [" << p->defaultText() << "] ["
      << p->constraintText() << "] " << p->deploymentWide() << " " << toString(p->role()) << " " << p->description();
    for (const std::string& ch : p->choices()) o << " " << ch;
    o << "\n";
  }
  for (const CounterSpec& k : c.declaredCounters()) o << k.name << " " << k.description << "\n";
  return o.str();
}

TEST(PluginManifest, DescribedComponentsDeclareWhatTheLoadedOnesDo) {
  ComponentRegistry loaded, described;
  loaded.loadPlugin(kGenuine);
  described.describePlugin(kGenuine);
  EXPECT_TRUE(described.plugins().empty());
  ASSERT_EQ(described.describedPlugins().size(), 1u);
  ASSERT_EQ(described.typeNames(), loaded.typeNames());
  for (const std::string& name : loaded.typeNames()) {
    const ComponentRegistry::Entry& a = *loaded.find(name);
    const ComponentRegistry::Entry& b = *described.find(name);
    EXPECT_FALSE(a.described);
    EXPECT_TRUE(b.described);
    EXPECT_EQ(a.description, b.description);
    EXPECT_EQ(declarations(*a.make()), declarations(*b.make())) << name;
    // A value is parsed and range-checked the same way.
    std::unique_ptr<Component> ca = a.make(), cb = b.make();
    for (ParameterBase* p : ca->parameters()) {
      for (const char* v : {"1e9", "-3", "0", "true", "bogus", ""}) {
        std::string wa, wb;
        EXPECT_EQ(p->set(v, wa), cb->findParameter(p->name())->set(v, wb)) << name << " " << p->name() << " " << v;
        EXPECT_EQ(wa, wb);
      }
    }
  }
  EXPECT_EQ(described.topicTypeNames(), loaded.topicTypeNames());
  // Described types have no type support: nothing can make a DDS entity of them.
  EXPECT_EQ(described.findTopicType("JointState")->make_support, nullptr);
  // And a described component cannot run.
  std::unique_ptr<Component> c = described.find("toy_counter")->make();
  EXPECT_THROW(c->onConfigure(), std::runtime_error);
}

// A copy of the genuine plugin with its manifest, in the work directory.
std::string copyGenuine(const std::string& name, const std::string& extra = "", mode_t mode = 0755) {
  const std::string lib = writeFile(name, bytesOf(kGenuine) + extra, mode);
  writeFile(name + ".manifest.json", bytesOf(pluginManifestPath(kGenuine)));
  return lib;
}

TEST(PluginGuard, BytesChangedAfterTheManifestWasMadeAreRefused) {
  // Appended bytes (the library still loads as ELF) and a flipped byte in the .comment section.
  const std::string appended = copyGenuine("libappended.so", std::string(16, '\0'));
  std::string flipped_bytes = bytesOf(kGenuine);
  const std::size_t comment = flipped_bytes.find("GCC: (");
  ASSERT_NE(comment, std::string::npos);
  flipped_bytes[comment] = 'g';
  const std::string flipped = writeFile("libflipped.so", flipped_bytes, 0755);
  writeFile("libflipped.so.manifest.json", bytesOf(pluginManifestPath(kGenuine)));
  const std::string expected = readPluginManifest(pluginManifestPath(kGenuine)).sha256;
  const int line = readPluginManifest(pluginManifestPath(kGenuine)).sha256_line;
  for (const std::string& lib : {appended, flipped}) {
    const std::string actual = sha256sum(lib);
    ASSERT_NE(actual, expected);
    const std::string why = "plugin '" + lib + "' not loaded: its bytes are not the ones its manifest describes: " + lib +
                            ".manifest.json:" + std::to_string(line) + " gives SHA-256 " + expected +
                            ", the file has " + actual + " (rebuild or reinstall it)";
    ComponentRegistry reg;
    try {
      reg.loadPlugin(lib);
      ADD_FAILURE() << "loaded " << lib;
    } catch (const PluginError& e) {
      EXPECT_EQ(std::string(e.what()), why);
    }
    try {
      reg.describePlugin(lib);
      ADD_FAILURE() << "described " << lib;
    } catch (const PluginError& e) {
      EXPECT_EQ(std::string(e.what()), why);
    }
    EXPECT_TRUE(reg.typeNames().empty());
  }
  // The same bytes with their manifest load; a digest required of them that is not theirs refuses.
  const std::string same = copyGenuine("libsame.so");
  ComponentRegistry reg;
  try {
    reg.loadPlugin(same, sha256Hex("other"));
    ADD_FAILURE() << "loaded";
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()), "plugin '" + same + "' not loaded: its bytes have SHA-256 " + expected +
                                         ", not the " + sha256Hex("other") + " required of it");
  }
  reg.loadPlugin(same, expected);
  EXPECT_NE(reg.find("toy_counter"), nullptr);
}

// The loader mapped the descriptor the digest was taken of, not the path: its object is named
// /proc/self/fd/N, and that descriptor is the copy's file.
TEST(PluginGuard, TheLoadedObjectIsTheDescriptorThatWasHashed) {
  const std::string lib = copyGenuine("libdescriptor.so", std::string(32, '\1'));
  writeFile("libdescriptor.so.manifest.json",
            [&] {
              PluginManifest m = readPluginManifest(pluginManifestPath(kGenuine));
              m.sha256 = sha256sum(lib);
              return manifestText(m);
            }());
  ComponentRegistry reg;
  reg.loadPlugin(lib);
  std::vector<std::string> names;
  ::dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* out) {
        static_cast<std::vector<std::string>*>(out)->push_back(info->dlpi_name ? info->dlpi_name : "");
        return 0;
      },
      &names);
  bool found = false;
  for (const std::string& n : names) {
    if (n.rfind("/proc/self/fd/", 0) != 0) continue;
    char real[PATH_MAX];
    if (::realpath(n.c_str(), real) != nullptr && lib == real) found = true;
  }
  EXPECT_TRUE(found) << "no loaded object /proc/self/fd/N is " << lib;
}

TEST(PluginGuard, ALibraryOthersMayWriteIsRefused) {
  const std::string lib = copyGenuine("libgroupwritable.so", "", 0775);
  ComponentRegistry reg;
  try {
    reg.loadPlugin(lib);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()),
              "plugin '" + lib + "' not loaded: it is writable by its group, which could change it between the check "
              "of its bytes and their load (chmod go-w it)");
  }
}

TEST(PluginGuard, AForgedNoteWithoutAManifestRunsNothing) {
  const std::string marker = kWork + "/marker-forged";
  ::mkdir(kWork.c_str(), 0755);
  ::unlink(marker.c_str());
  ::setenv("SINGULARIS_TEST_MARKER", marker.c_str(), 1);
  const std::string why = "plugin '" + kForged + "' not loaded: " + kForged +
                          ".manifest.json: no manifest (the library has none beside it: rebuild or reinstall it)";
  ComponentRegistry reg;
  for (bool load : {true, false}) {
    try {
      load ? reg.loadPlugin(kForged) : reg.describePlugin(kForged);
      ADD_FAILURE() << (load ? "loaded" : "described");
    } catch (const PluginError& e) {
      EXPECT_EQ(std::string(e.what()), why);
    }
  }
  ::unsetenv("SINGULARIS_TEST_MARKER");
  EXPECT_FALSE(exists(marker)) << "the library's constructor ran";
}

// A manifest written for the forged library with its true digest (what anyone who can write the
// library can do): describing it registers what the manifest says and runs nothing of it.
TEST(PluginGuard, AForgedManifestIsDescribedAndNothingRuns) {
  const std::string marker = kWork + "/marker-forged-manifest";
  const std::string lib = writeFile("libforged_copy.so", bytesOf(kForged), 0755);
  std::string text = smallManifest();
  const std::size_t at = text.find(sha256Hex("x"));
  text.replace(at, 64, sha256sum(lib));
  writeFile("libforged_copy.so.manifest.json", text);
  ::unlink(marker.c_str());
  ::setenv("SINGULARIS_TEST_MARKER", marker.c_str(), 1);
  ComponentRegistry reg;
  reg.describePlugin(lib);
  ::unsetenv("SINGULARIS_TEST_MARKER");
  EXPECT_FALSE(exists(marker)) << "the library's constructor ran";
  ASSERT_NE(reg.find("thing"), nullptr);
  EXPECT_TRUE(reg.find("thing")->described);
  EXPECT_EQ(reg.find("thing")->make()->findParameter("gain")->constraintText(), "[-10, 10]");
}

}  // namespace
