// The IDL text embedded in singularis_idl: every type is described, self-contained, and a
// parser that is not ours (fastddsgen, without include paths or preprocessor) accepts each text.
#include "singularis/framework/topic_type.hpp"
#include "singularis/msg/idl_text.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using namespace singularis;

TEST(Idl, EveryStructIsListed) {
  std::vector<std::string> names;
  for (const msg::IdlType& t : msg::idlTypes()) names.push_back(t.name);
  for (const char* n :
       {"singularis::msg::CycleStamp", "singularis::msg::JointState", "singularis::msg::ReplanPolicy",
        "singularis::msg::JointTorqueCommand",
        "singularis::msg::ModelState", "singularis::msg::Region", "singularis::msg::RegionState",
        "singularis::msg::TaskReference", "singularis::msg::TrajectoryGoal", "singularis::msg::ComponentStatus",
        "singularis::msg::SwitchRequest", "singularis::msg::SwitchReply", "singularis::msg::LoadRequest",
        "singularis::msg::LoadReply", "singularis::msg::CommandAudit",
        "singularis::msg::ProcessState"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_EQ(names.size(), 16u);
}

TEST(Idl, TextIsSelfContainedAndOrdered) {
  const std::string t = msg::idlText("singularis::msg::JointState");
  ASSERT_FALSE(t.empty());
  EXPECT_EQ(t, msg::idlText("JointState"));
  EXPECT_EQ(t.find("#include"), std::string::npos);
  EXPECT_EQ(t.find("\n#"), std::string::npos);
  const std::size_t stamp = t.find("struct CycleStamp");
  const std::size_t state = t.find("struct JointState");
  ASSERT_NE(stamp, std::string::npos);
  ASSERT_NE(state, std::string::npos);
  EXPECT_LT(stamp, state);
  EXPECT_NE(t.find("const unsigned short MAX_DOF = 12;"), std::string::npos);
  EXPECT_TRUE(msg::idlText("NoSuchType").empty());
  EXPECT_NE(msg::idlFileText("Common.idl").find("struct CycleStamp"), std::string::npos);
  EXPECT_EQ(msg::idlFileNames().front(), "Common.idl");
}

TEST(Idl, EveryTopicTypeHasItsText) {
  for (const framework::TopicType* t : framework::builtinTopicTypes()) {
    const std::string text = msg::idlText(t->dds_name);
    const std::string short_name = t->dds_name.substr(t->dds_name.rfind("::") + 2);
    EXPECT_NE(text.find("struct " + short_name + " {"), std::string::npos) << t->dds_name;
    EXPECT_TRUE(t->bounded) << t->dds_name << " must be fixed-size for data-sharing";
    EXPECT_EQ(t->name, short_name);
  }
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
  for (const framework::TopicType* t : framework::builtinTopicTypes()) {
    const std::string stem = t->name;
    std::ofstream(dir / (stem + ".idl")) << msg::idlText(t->dds_name);
    files += " " + (dir / (stem + ".idl")).string();
  }
  const std::string cmd =
      "cd " + dir.string() + " && " + gen + " -ppDisable -replace -d out" + files + " > log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << (dir / "log.txt");
  std::ifstream log(dir / "log.txt");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_EQ(ss.str().find("rror"), std::string::npos) << ss.str();
  for (const framework::TopicType* t : framework::builtinTopicTypes())
    EXPECT_TRUE(fs::exists(dir / "out" / (t->name + "PubSubTypes.cxx"))) << t->name;
}

}  // namespace
