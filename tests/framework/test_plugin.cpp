// Plugins: a component library built in the test tree is found by the name a deployment gives it
// (or by its path) and its components run; libraries that cannot serve are refused with a
// message naming them.
#include "singularis/framework/plugin_manifest.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/framework/sha256.hpp"
#include "test_components.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <thread>

namespace {

using namespace singularis::framework;

const std::string kPluginDir = FWTEST_PLUGIN_DIR;
const std::string kToys = kPluginDir + "/libsingularis_test_toys.so";

// The manifest of a library that the build cannot describe, since it cannot be loaded (it lacks a
// symbol, or exports another ABI version): its digest and no component, so that what comes after
// the file checks (dlopen, the symbols) is what refuses it.
void writeManifestFor(const std::string& lib) {
  std::ifstream in(lib, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  PluginManifest m;
  m.library = lib.substr(lib.rfind('/') + 1);
  m.sha256 = sha256Hex(bytes);
  m.abi_version = kPluginAbiVersion;
  std::ofstream(pluginManifestPath(lib), std::ios::trunc) << manifestText(m);
}

std::string deploymentWithPlugin(const std::string& library) {
  return R"(<deployment domain="97" time_mode="lockstep">
  <profiles file=")" FWTEST_PROFILES R"("/>
  <plugin library=")" +
         library + R"("/>
  <topic name="state" type="JointState"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
)";
}

TEST(Plugin, LoadedByNameFromTheDeploymentAndRun) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidateOptions o;
  o.plugin_path = {kPluginDir};
  ValidationResult v = validateDeployment(std::string(FWTEST_DIR) + "/good/plugin_chain.xml", reg, o);
  ASSERT_TRUE(v.ok()) << v.diagnostics.format();
  ASSERT_EQ(v.deployment.plugins.size(), 1u);
  EXPECT_EQ(v.deployment.plugins[0].path, kToys);
  ASSERT_NE(reg.find("toy_scale"), nullptr);
  EXPECT_NE(reg.find("toy_scale")->library.find("libsingularis_test_toys.so"), std::string::npos);
  EXPECT_EQ(reg.find("test_sink")->library, "");  // registered in-process

  RuntimeOptions ro;
  ro.domain = 87;  // (97 is Runtime.CyclesThatCanNoLongerCompleteAreSkipped's: ctest runs them side by side)
  Runtime rt(v.deployment, "main", reg, ro);
  rt.start();
  for (int i = 0; i < 15000 && rt.state("sink") != LifecycleState::kFinished; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(rt.state("sink"), LifecycleState::kFinished) << formatReport(rt.report());
  auto* sink = dynamic_cast<fwtest::Sink*>(rt.find("sink"));
  ASSERT_NE(sink, nullptr);
  ASSERT_EQ(sink->cycles.size(), 60u);
  for (std::size_t i = 0; i < sink->cycles.size(); ++i) {
    if (i > 0) {
      ASSERT_GT(sink->cycles[i], sink->cycles[i - 1]);
    }
    // counter: q_1 = 0.5 k + 1; scale (negate, gain -3): tau = 3 q.
    const double k = static_cast<double>(sink->cycles[i]);
    EXPECT_DOUBLE_EQ(sink->tau[i], 3.0 * (0.5 * k + 1.0)) << i;
  }
  rt.stop();
}

TEST(Plugin, LoadedByPath) {
  ComponentRegistry reg;
  ValidationResult v = validateDeploymentText(deploymentWithPlugin(kToys), "/tmp/by_path.xml", reg);
  EXPECT_TRUE(v.ok()) << v.diagnostics.format();
  EXPECT_NE(reg.find("toy_counter"), nullptr);
}

TEST(Plugin, FoundThroughTheEnvironment) {
  ::setenv("SINGULARIS_PLUGIN_PATH", ("/nonexistent:" + kPluginDir).c_str(), 1);
  ComponentRegistry reg;
  ValidationResult v = validateDeploymentText(deploymentWithPlugin("singularis_test_toys"), "/tmp/by_env.xml", reg);
  ::unsetenv("SINGULARIS_PLUGIN_PATH");
  EXPECT_TRUE(v.ok()) << v.diagnostics.format();
}

TEST(Plugin, NotFoundNamesWhereItLooked) {
  ComponentRegistry reg;
  ValidateOptions o;
  o.plugin_path = {kPluginDir};
  ValidationResult v = validateDeploymentText(deploymentWithPlugin("no_such_toys"), "/tmp/missing.xml", reg, o);
  ASSERT_FALSE(v.ok());
  const std::string m = v.diagnostics.format();
  EXPECT_NE(m.find("/tmp/missing.xml:3:11: error: plugin 'no_such_toys' not found; looked for: " + kPluginDir +
                   "/libno_such_toys.so"),
            std::string::npos)
      << m;
  // And the component type it would have provided is unknown.
  EXPECT_NE(m.find("component 'counter': unknown component type 'toy_counter'"), std::string::npos) << m;
}

TEST(Plugin, LibraryWithoutTheNoteIsRefusedUnloaded) {
  ComponentRegistry reg;
  try {
    reg.loadPlugin(kPluginDir + "/libsingularis_test_notaplugin.so");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()), "plugin '" + kPluginDir +
                                         "/libsingularis_test_notaplugin.so' not loaded: an ELF file without the "
                                         "Singularis component note: not built with SINGULARIS_PLUGIN");
  }
}

// The second line, after dlopen: a library with the note must also export the symbols.
TEST(Plugin, LibraryWithTheNoteButWithoutTheRegistrationSymbolIsRefused) {
  writeManifestFor(kPluginDir + "/libsingularis_test_noteonly.so");
  ComponentRegistry reg;
  try {
    reg.loadPlugin(kPluginDir + "/libsingularis_test_noteonly.so");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(
        std::string(e.what()).find("libsingularis_test_noteonly.so' is not a Singularis component library: it does "
                                   "not export singularis_plugin_abi_version"),
        std::string::npos)
        << e.what();
  }
}

TEST(Plugin, WrongAbiVersionIsRefused) {
  ComponentRegistry reg;
  try {
    reg.loadPlugin(kPluginDir + "/libsingularis_test_wrongabi.so");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("libsingularis_test_wrongabi.so' not loaded: built for plugin ABI version "
                                         "9999, this framework has " +
                                         std::to_string(kPluginAbiVersion)),
              std::string::npos)
        << e.what();
  }
}

// The second line: the exported version must agree with the note's.
TEST(Plugin, ExportedAbiVersionOtherThanTheNotesIsRefused) {
  writeManifestFor(kPluginDir + "/libsingularis_test_mismatchedabi.so");
  ComponentRegistry reg;
  try {
    reg.loadPlugin(kPluginDir + "/libsingularis_test_mismatchedabi.so");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("libsingularis_test_mismatchedabi.so' was built for plugin ABI version 9998, "
                                         "this framework has version " +
                                         std::to_string(kPluginAbiVersion) + ": rebuild it"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(reg.plugins().empty());
}

TEST(Plugin, NonElfFileIsRefusedUnloaded) {
  ComponentRegistry reg;
  try {
    reg.loadPlugin(std::string(FWTEST_DIR) + "/good/periodic.xml");
    FAIL();
  } catch (const PluginError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("periodic.xml' not loaded: not an ELF file"), std::string::npos) << m;
  }
}

TEST(Plugin, DlopenFailureCarriesDlerror) {
  // A copy of a real plugin whose program header offset (e_phoff, bytes 32..39) points past its
  // end: its note is intact, dlopen fails.
  std::ifstream in(kToys, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 64u);
  for (int i = 32; i < 40; ++i) bytes[static_cast<std::size_t>(i)] = i == 36 ? '\x01' : '\0';
  const std::string copy = std::string(FWTEST_WORK_DIR) + "/bad_phoff_toys.so";
  std::ofstream(copy, std::ios::binary | std::ios::trunc) << bytes;
  writeManifestFor(copy);
  ComponentRegistry reg;
  try {
    reg.loadPlugin(copy);
    FAIL();
  } catch (const PluginError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot load plugin '" + copy + "': "), std::string::npos) << m;
    // dlerror() names the file (the registry puts its path for the /proc/self/fd name it loaded)
    EXPECT_NE(m.find("bad_phoff_toys.so: "), std::string::npos) << m;
    EXPECT_EQ(m.find("/proc/self/fd/"), std::string::npos) << m;
  }
}

TEST(Plugin, TypeNamesCannotCollide) {
  ComponentRegistry reg;
  reg.add<fwtest::Sink>("toy_scale", "squats on a plugin's name");
  try {
    reg.loadPlugin(kToys);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(
        std::string(e.what()).find("component type 'toy_scale' registered twice: by this program and by plugin '"),
        std::string::npos)
        << e.what();
  }
  // All or nothing: nothing of the refused library stays registered.
  EXPECT_EQ(reg.find("toy_counter"), nullptr);
  EXPECT_TRUE(reg.plugins().empty());
  // Loading the same library twice is harmless.
  ComponentRegistry other;
  other.loadPlugin(kToys);
  other.loadPlugin(kToys);
  EXPECT_EQ(other.plugins().size(), 1u);
  EXPECT_EQ(other.typeNames(), (std::vector<std::string>{"toy_counter", "toy_fail", "toy_logger", "toy_scale"}));
}

}  // namespace
