// writeFileAtomically: the file is written whole or left as it was, and no temporary file stays.
#include "singularis/framework/atomic_file.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The entries of a directory (to see that no temporary file was left).
std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().empty() ? 0 : 1;
  return n;
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("singularis-atomic-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesTheWholeTextWithPlainPermissionsAndReplacesAnOldFile) {
  const fs::path f = dir_ / "out.json";
  std::string big(300000, 'x');
  for (std::size_t i = 0; i < big.size(); i += 997) big[i] = '\n';
  singularis::framework::writeFileAtomically(f.string(), big);
  EXPECT_EQ(readAll(f), big);
  singularis::framework::writeFileAtomically(f.string(), "{}\n");
  EXPECT_EQ(readAll(f), "{}\n");
  EXPECT_EQ(entries(dir_), 1u);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  struct stat st {};
  ASSERT_EQ(::stat(f.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
}

TEST_F(AtomicFile, AFailedWriteLeavesTheTargetAsItWasAndNoTemporaryFile) {
  // The target is a directory with an entry: rename cannot replace it.
  const fs::path target = dir_ / "busy";
  fs::create_directories(target / "inside");
  try {
    singularis::framework::writeFileAtomically(target.string(), "text");
    ADD_FAILURE() << "wrote over a directory";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot write '" + target.string() + "': ", 0), 0u) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(target / "inside"));
  EXPECT_EQ(entries(dir_), 1u) << "a temporary file was left beside the target";
  // A directory that does not exist: nothing is created anywhere.
  const fs::path missing = dir_ / "no" / "such" / "out.json";
  EXPECT_THROW(singularis::framework::writeFileAtomically(missing.string(), "text"), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

}  // namespace
