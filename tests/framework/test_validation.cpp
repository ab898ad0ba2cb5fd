// Deployment validation: every file of bad/ fails with exactly the errors its "expect:" comments
// state (file:line:column, component, port, message; "..." stands for text that depends on the
// machine, such as build paths); every file of good/ passes.
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"
#include "test_components.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace {

using namespace singularis::framework;
namespace fs = std::filesystem;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(fs::path(FWTEST_DIR) / dir))
    if (e.path().extension() == ".xml") v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

// Whether `text` contains the pieces of `pattern` separated by "..." in order.
bool matches(const std::string& text, const std::string& pattern) {
  std::size_t at = 0, start = 0;
  while (true) {
    const std::size_t dots = pattern.find("...", start);
    const std::string piece = pattern.substr(start, dots == std::string::npos ? std::string::npos : dots - start);
    const std::size_t found = text.find(piece, at);
    if (found == std::string::npos) return false;
    at = found + piece.size();
    if (dots == std::string::npos) return true;
    start = dots + 3;
  }
}

ValidationResult validate(const std::string& relative, ComponentRegistry& reg) {
  fwtest::registerTestComponents(reg);
  ValidateOptions o;
  o.plugin_path = {FWTEST_PLUGIN_DIR};
  return validateDeployment((fs::path(FWTEST_DIR) / relative).string(), reg, o);
}

std::string testName(const testing::TestParamInfo<std::string>& info) {
  std::string s = info.param.substr(0, info.param.size() - 4);
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

class BadDeployment : public testing::TestWithParam<std::string> {};

TEST_P(BadDeployment, ReportsExactlyTheExpectedErrors) {
  const std::string text = readFile(fs::path(FWTEST_DIR) / "bad" / GetParam());
  std::vector<std::string> expected;
  const std::regex expect_re("<!-- expect: (.*) -->");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), expect_re); it != std::sregex_iterator(); ++it)
    expected.push_back((*it)[1].str());
  ASSERT_FALSE(expected.empty()) << GetParam() << " has no <!-- expect: ... --> line";

  ComponentRegistry reg;
  const ValidationResult r = validate("bad/" + GetParam(), reg);
  std::vector<std::string> errors;
  for (const Diagnostic& d : r.diagnostics.items())
    if (d.severity == Diagnostic::Severity::kError) errors.push_back(d.format());
  std::string all;
  for (const std::string& e : errors) all += "  " + e + "\n";
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(errors.size(), expected.size()) << "errors reported:\n" << all;
  for (const std::string& want : expected) {
    const bool found =
        std::any_of(errors.begin(), errors.end(), [&](const std::string& e) { return matches(e, want); });
    EXPECT_TRUE(found) << "expected: " << want << "\nerrors reported:\n" << all;
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadDeployment, testing::ValuesIn(filesIn("bad")), testName);

class GoodDeployment : public testing::TestWithParam<std::string> {};

TEST_P(GoodDeployment, Validates) {
  ComponentRegistry reg;
  const ValidationResult r = validate("good/" + GetParam(), reg);
  EXPECT_TRUE(r.ok()) << r.diagnostics.format();
  EXPECT_TRUE(r.diagnostics.items().empty()) << r.diagnostics.format();
}

INSTANTIATE_TEST_SUITE_P(Corpus, GoodDeployment, testing::ValuesIn(filesIn("good")), testName);

TEST(Validation, EmbeddedSchemaIsTheRepositorysFile) {
  EXPECT_EQ(deploymentSchema(), readFile(fs::path(FWTEST_DIR) / "../../deploy/schema/deployment.xsd"));
}

TEST(Validation, ModelOfAGoodFile) {
  ComponentRegistry reg;
  const ValidationResult r = validate("good/switch.xml", reg);
  ASSERT_TRUE(r.ok()) << r.diagnostics.format();
  const Deployment& d = r.deployment;
  EXPECT_EQ(d.name, "switch");
  EXPECT_EQ(d.domain, 90);
  EXPECT_EQ(d.time_mode, TimeMode::kLockstep);
  EXPECT_DOUBLE_EQ(d.match_timeout, 10.0);
  ASSERT_EQ(d.processes.size(), 1u);
  const ComponentSpec* b = d.findComponent("ctrl_b");
  ASSERT_NE(b, nullptr);
  EXPECT_FALSE(b->start_active);
  EXPECT_EQ(b->group, "controllers");
  EXPECT_EQ(b->trigger.kind, TriggerSpec::Kind::kData);
  EXPECT_EQ(b->trigger.inputs, (std::vector<std::string>{"state", "ref"}));
  ASSERT_EQ(b->params.size(), 1u);
  EXPECT_EQ(b->params[0].value, "5");
  EXPECT_EQ(b->where.line, 26);
  EXPECT_EQ(b->where.column, 5);
  EXPECT_EQ(d.endpoints("cmd", PortDirection::kOutput).size(), 2u);
  EXPECT_EQ(d.endpoints("state", PortDirection::kInput).size(), 3u);
  const TopicSpec* cmd = d.findTopic("cmd");
  ASSERT_NE(cmd, nullptr);
  EXPECT_TRUE(cmd->command);
}

TEST(Validation, DomainOverride) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidateOptions o;
  o.domain = 123;
  const ValidationResult r = validateDeployment((fs::path(FWTEST_DIR) / "good/periodic.xml").string(), reg, o);
  EXPECT_EQ(r.deployment.domain, 123);
}

TEST(Validation, UnreadableFile) {
  ComponentRegistry reg;
  const ValidationResult r = validateDeployment("/nonexistent/deploy.xml", reg);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics.items()[0].format(), "/nonexistent/deploy.xml: error: cannot read the deployment file");
}

}  // namespace
