// writeFileAtomically: the file is written whole or left as it was, and no temporary file stays.
#include "singularis/framework/atomic_file.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/sysmacros.h>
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

TEST_F(AtomicFile, ADirectoryOrAMissingDirectoryIsRefusedAndNothingIsCreated) {
  const fs::path target = dir_ / "busy";
  fs::create_directories(target / "inside");
  try {
    singularis::framework::writeFileAtomically(target.string(), "text");
    ADD_FAILURE() << "wrote over a directory";
  } catch (const singularis::framework::OutputFileError& e) {
    EXPECT_EQ(std::string(e.what()), "'" + target.string() + "': is a directory (an output is written only to a "
                                                                 "regular file)");
  }
  EXPECT_TRUE(fs::is_directory(target / "inside"));
  EXPECT_EQ(entries(dir_), 1u) << "a temporary file was left beside the target";
  // A directory that does not exist: nothing is created anywhere.
  const fs::path missing = dir_ / "no" / "such" / "out.json";
  EXPECT_THROW(singularis::framework::writeFileAtomically(missing.string(), "text"),
               singularis::framework::OutputFileError);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

// A scratch device node (what /dev/null is: c 1 3), a FIFO and a symlink to the device, never the
// real /dev/null: none is replaced or written, by the atomic writer, the streaming one or the
// in-place one.
TEST_F(AtomicFile, NeitherWriterReplacesOrWritesADeviceAFifoOrASymlinkToADevice) {
  const fs::path dev = dir_ / "null", fifo = dir_ / "fifo", link = dir_ / "link";
  if (::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) FAIL() << "mknod needs root (CAP_MKNOD)";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink(dev, link);
  using singularis::framework::OutputFileError;
  const std::pair<fs::path, std::string> cases[] = {
      {dev, "is a character device"}, {fifo, "is a FIFO"}, {link, "is a symlink to a character device"}};
  for (const auto& [path, kind] : cases) {
    for (int writer = 0; writer < 3; ++writer) {
      try {
        if (writer == 0) singularis::framework::writeFileAtomically(path.string(), "text");
        if (writer == 1) singularis::framework::AtomicOutputFile out(path.string(), "--csv");
        if (writer == 2) ::close(singularis::framework::openOutputFileInPlace(path.string(), "-o"));
        ADD_FAILURE() << path << " was accepted by writer " << writer;
      } catch (const OutputFileError& e) {
        EXPECT_NE(std::string(e.what()).find(kind), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
      }
    }
  }
  struct stat st {};
  ASSERT_EQ(::lstat(dev.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_EQ(st.st_rdev, makedev(1, 3));
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(entries(dir_), 3u) << "a temporary file was left";
}

TEST_F(AtomicFile, ASymlinkToARegularFileHasItsTargetWrittenAndTheLinkKept) {
  const fs::path target = dir_ / "target.json", link = dir_ / "link.json";
  { std::ofstream(target) << "old"; }
  fs::create_symlink(target, link);
  singularis::framework::writeFileAtomically(link.string(), "new");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(readAll(target), "new");
  // In place: truncated and written through the link's target.
  const int fd = singularis::framework::openOutputFileInPlace(link.string());
  ASSERT_EQ(::write(fd, "x", 1), 1);
  ::close(fd);
  EXPECT_EQ(readAll(target), "x");
  EXPECT_EQ(entries(dir_), 2u);
}

TEST_F(AtomicFile, AStreamedFileAppearsOnlyWhenCommitted) {
  const fs::path f = dir_ / "run.csv";
  {
    singularis::framework::AtomicOutputFile out(f.string());
    std::fputs("t,q1\n", out.stream());
    EXPECT_FALSE(fs::exists(f));
  }  // not committed: nothing stays
  EXPECT_EQ(entries(dir_), 0u);
  singularis::framework::AtomicOutputFile out(f.string());
  std::fputs("t,q1\n", out.stream());
  out.commit();
  EXPECT_EQ(readAll(f), "t,q1\n");
  EXPECT_EQ(entries(dir_), 1u);
}

}  // namespace
