// The IDL text embedded in the types libraries (the framework's singularis_idl and the robot
// plugin's singularis_robot_msgs, both built by singularis_add_idl_types): every type is
// described, self-contained (a robot type's text resolves #include "Common.idl" from the
// framework's files), carries its size bound, and a parser that is not ours (fastddsgen, without
// include paths or preprocessor) accepts each text.
#include "singularis/framework/registry.hpp"
#include "singularis/framework/topic_type.hpp"
#include "singularis/msg/idl_text.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using namespace singularis;

std::vector<std::string> structNames(const std::vector<msg::IdlType>& types) {
  std::vector<std::string> names;
  for (const msg::IdlType& t : types) names.push_back(t.name);
  return names;
}

// Every topic type a deployment of the robot application knows: the framework's, then the plugin's.
std::vector<const framework::TopicType*> allTopicTypes() {
  framework::ComponentRegistry registry;
  robot_msgs::addTopicTypes(registry);
  return registry.topicTypes();
}

TEST(Idl, TheFrameworkHasOnlyItsOwnStructs) {
  EXPECT_EQ(structNames(msg::idlTypes()),
            (std::vector<std::string>{"singularis::msg::CycleStamp", "singularis::msg::ComponentStatus",
                                      "singularis::msg::SwitchRequest", "singularis::msg::SwitchReply",
                                      "singularis::msg::LoadRequest", "singularis::msg::LoadReply",
                                      "singularis::msg::ProcessState", "singularis::msg::TypeDescription"}));
  EXPECT_EQ(msg::idlFileNames(), (std::vector<std::string>{"Common.idl", "ComponentStatus.idl", "ControllerSwitch.idl",
                                                            "ProcessState.idl", "TypeDescription.idl"}));
}

TEST(Idl, TheRobotTypesAreThePluginLibrarys) {
  EXPECT_EQ(structNames(msg::idlTypes(robot_msgs::idlFiles())),
            (std::vector<std::string>{"singularis::msg::JointState", "singularis::msg::ReplanPolicy", "singularis::msg::JointTorqueCommand",
                                      "singularis::msg::ModelState", "singularis::msg::Region",
                                      "singularis::msg::RegionState", "singularis::msg::TaskReference",
                                      "singularis::msg::CommandAudit"}));
  // Not the framework's: a registry without the plugin does not know them.
  framework::ComponentRegistry bare;
  EXPECT_EQ(bare.findTopicType("JointState"), nullptr);
  EXPECT_EQ(bare.topicTypes().size(), framework::builtinTopicTypes().size());
  EXPECT_TRUE(msg::idlText("JointState").empty());
  // ModelState no longer carries Lambda (never filled, 288 bytes a sample).
  EXPECT_EQ(framework::TopicTraits<msg::ModelState>::type().idl.find("Lambda"), std::string::npos);
}

TEST(Idl, TextIsSelfContainedAndOrdered) {
  const std::string t = msg::idlText("singularis::msg::JointState", robot_msgs::idlFiles());
  ASSERT_FALSE(t.empty());
  EXPECT_EQ(t, msg::idlText("JointState", robot_msgs::idlFiles()));
  EXPECT_EQ(t, framework::TopicTraits<msg::JointState>::type().idl);
  EXPECT_EQ(t.find("#include"), std::string::npos);
  EXPECT_EQ(t.find("\n#"), std::string::npos);
  // Common.idl comes from the framework's embedded files, before the type that uses it.
  const std::size_t stamp = t.find("struct CycleStamp");
  const std::size_t state = t.find("struct JointState");
  ASSERT_NE(stamp, std::string::npos);
  ASSERT_NE(state, std::string::npos);
  EXPECT_LT(stamp, state);
  EXPECT_LT(t.find("// ---- Common.idl ----"), t.find("// ---- JointState.idl ----"));
  EXPECT_NE(t.find("const unsigned short MAX_DOF = 12;"), std::string::npos);
  EXPECT_TRUE(msg::idlText("NoSuchType").empty());
  EXPECT_NE(msg::idlFileText("Common.idl").find("struct CycleStamp"), std::string::npos);
}

TEST(Idl, AnIncludeFoundNowhereGivesNoText) {
  static const msg::IdlFile files[] = {
      {"A.idl", "#include \"Common.idl\"\n#include \"Missing.idl\"\nmodule a { struct A { long x; }; };\n"},
      {"B.idl", "#include \"Common.idl\"\nmodule a { struct B { singularis::msg::CycleStamp stamp; }; };\n"}};
  const msg::IdlFiles set{files, 2};
  EXPECT_TRUE(msg::idlText("a::A", set).empty());
  const std::string b = msg::idlText("B", set);
  EXPECT_NE(b.find("struct CycleStamp"), std::string::npos);
  EXPECT_NE(b.find("struct B {"), std::string::npos);
}

TEST(Idl, EveryTopicTypeHasItsTextAndBound) {
  for (const framework::TopicType* t : allTopicTypes()) {
    const std::string short_name = t->dds_name.substr(t->dds_name.rfind("::") + 2);
    EXPECT_NE(t->idl.find("struct " + short_name + " {"), std::string::npos) << t->dds_name;
    EXPECT_TRUE(t->bounded) << t->dds_name << " must be fixed-size for data-sharing";
    EXPECT_EQ(t->name, short_name);
    EXPECT_GT(t->max_serialized_size, 4u) << t->dds_name;
    // Every struct of the text (its own and the included ones) is @final: plain XCDR1, which Fast
    // DDS 2.9 speaks, whatever a newer code generator would default to (appendable, XCDR2).
    const auto trimmed = [](const std::string& l) {
      const std::size_t at = l.find_first_not_of(" \t");
      return at == std::string::npos ? std::string() : l.substr(at);
    };
    std::istringstream lines(t->idl);
    std::string line, previous;
    int structs = 0;
    while (std::getline(lines, line)) {
      if (trimmed(line).rfind("struct ", 0) == 0) {
        ++structs;
        EXPECT_EQ(trimmed(previous), "@final") << t->dds_name << ": " << line;
      }
      previous = line;
    }
    EXPECT_GT(structs, 0) << t->dds_name;
  }
  // Counted by hand from the IDL with CDR's alignment rules, plus 4 bytes of encapsulation:
  // JointState: stamp 16, dof 2 (pad to 24), q, qd, tau_applied 3 * 96, status 2, saturated 2 = 316.
  EXPECT_EQ(framework::TopicTraits<msg::JointState>::type().max_serialized_size, 316u + 4u);
  // ProcessState: stamp 16, two string<63> (4 + 64 each) = 152, state 2 (pad to 160), epoch_ns 8,
  // string<255> 4 + 256 = 428, participant octet[12] = 440.
  EXPECT_EQ(framework::TopicTraits<msg::ProcessState>::type().max_serialized_size, 440u + 4u);
}

TEST(Idl, TheRegistryRefusesATypeWithoutText) {
  framework::ComponentRegistry registry;
  static framework::TopicType bare = framework::TopicTraits<msg::JointState>::type();
  bare.name = "BareJointState";
  bare.dds_name = "test::BareJointState";
  bare.idl.clear();
  EXPECT_THROW(registry.addTopicType(bare), framework::PluginError);
  // And a second short name for a DDS type it has.
  static framework::TopicType alias = framework::TopicTraits<msg::ProcessState>::type();
  alias.name = "Process";
  EXPECT_THROW(registry.addTopicType(alias), framework::PluginError);
}

// Each self-contained text, alone in a file, compiles with fastddsgen's preprocessor disabled.
TEST(Idl, FastddsgenAcceptsEachSelfContainedText) {
  const std::string gen = FWTEST_FASTDDSGEN;
  // The build itself needs fastddsgen (the types are generated at build time), so it is there.
  ASSERT_FALSE(gen.empty()) << "fastddsgen not found at configure time";
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(FWTEST_WORK_DIR) / "idl_self_contained";
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  std::string files;
  const std::vector<const framework::TopicType*> types = allTopicTypes();
  for (const framework::TopicType* t : types) {
    const std::string stem = t->name;
    std::ofstream(dir / (stem + ".idl")) << t->idl;
    files += " " + (dir / (stem + ".idl")).string();
  }
  const std::string cmd =
      "cd " + dir.string() + " && " + gen + " -ppDisable -replace -d out" + files + " > log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << (dir / "log.txt");
  std::ifstream log(dir / "log.txt");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_EQ(ss.str().find("rror"), std::string::npos) << ss.str();
  for (const framework::TopicType* t : types)
    EXPECT_TRUE(fs::exists(dir / "out" / (t->name + "PubSubTypes.cxx"))) << t->name;
}

}  // namespace
