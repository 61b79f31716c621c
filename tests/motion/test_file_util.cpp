// Atomic writes (motion/file_util.h).
#include <gtest/gtest.h>

#include <filesystem>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/temp_cleanup.h"
#include "test_support.h"

using namespace ainb::motion;
namespace fs = std::filesystem;

TEST(FileUtil, WriteKeepsModeAndLinksAndLeavesNoTemp) {
  const std::string dir = ainb::test::ScratchDir("file_util");
  const std::string file = dir + "/a.txt";
  WriteFileAtomic(file, "one");
  ASSERT_EQ(::chmod(file.c_str(), 0600), 0);
  WriteFileAtomic(file, "two");
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u) << "overwriting resets the mode";
  EXPECT_EQ(ReadFileBytes(file), "two");
  // Through a link: the link stays a link, its target gets the bytes.
  fs::create_symlink("a.txt", dir + "/link.txt");
  WriteFileAtomic(dir + "/link.txt", "three");
  EXPECT_TRUE(fs::is_symlink(dir + "/link.txt"));
  EXPECT_EQ(ReadFileBytes(file), "three");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  EXPECT_THROW(WriteFileAtomic(dir + "/no/such/b.txt", "x"), Error);
}

// A write killed with -9 leaves its temp file; the next write to the same
// target removes it (its process is gone), not a live process's.
TEST(FileUtil, NextWriteRemovesTempsOfDeadProcesses) {
  const std::string dir = ainb::test::ScratchDir("file_util_stale");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ::waitpid(child, &status, 0);  // child's pid is now free
  const std::string dead = dir + "/out.glb.tmp-" + std::to_string(child) + "-42";
  const std::string live = dir + "/out.glb.tmp-" + std::to_string(::getppid()) + "-7";
  const std::string other = dir + "/other.glb.tmp-" + std::to_string(child) + "-1";
  for (const std::string& p : {dead, live, other}) WriteFileAtomic(p, "partial");
  WriteFileAtomic(dir + "/out.glb", "complete");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live)) << "a running process's temp file is left alone";
  EXPECT_TRUE(fs::exists(other)) << "only the target's own temp files";
  EXPECT_EQ(ReadFileBytes(dir + "/out.glb"), "complete");
}

TEST(FileUtil, SignalledWriteLeavesNoTempFile) {
  // A child writes 32 MB files over and over; SIGTERM lands mid-write
  // (almost always) or between writes. Either way no OUT.tmp-* stays, the
  // target is whole or absent, and the child dies of the signal.
  const std::string dir = ainb::test::ScratchDir("file_util_signal");
  const std::string file = dir + "/big.bin";
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    RemoveTempFilesOnSignals();
    const std::string bytes(32u << 20, 'x');
    ::close(pipe_fd[0]);
    bool told = false;
    for (;;) {
      if (!told) told = ::write(pipe_fd[1], "g", 1) == 1;  // the parent waits for the first write to start
      WriteFileAtomic(file, bytes);
    }
  }
  ::close(pipe_fd[1]);
  char c = 0;
  ASSERT_EQ(::read(pipe_fd[0], &c, 1), 1);
  ::close(pipe_fd[0]);
  ::usleep(150 * 1000);
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "the child should die of the signal";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << "left behind: " << e.path();
  if (fs::exists(file)) {
    EXPECT_EQ(fs::file_size(file), 32u << 20);
  }
  EXPECT_EQ(TempFilesInFlight(), 0);
}
