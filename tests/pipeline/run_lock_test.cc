// The run folder's lock against another process for real (a forked child holding it, shared or
// exclusive), and its re-entrance within one process.

#include "satstereo/pipeline/run_lock.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "satstereo/core/error.h"
#include "test_support.h"

namespace satstereo {
namespace {

using Mode = RunFolderLock::Mode;

// A child process that takes the folder's lock (flock, as another satstereo would) and holds it
// until the returned pipe is closed; its pid in *child.
int HoldInChild(const std::string& dir, Mode mode, pid_t* child) {
  int ready[2], release[2];
  EXPECT_EQ(::pipe(ready), 0);
  EXPECT_EQ(::pipe(release), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(ready[0]);
    ::close(release[1]);
    const int fd = ::open(RunFolderLock::LockPath(dir).c_str(), O_RDWR | O_CREAT, 0644);
    const bool held = fd >= 0 && ::flock(fd, mode == Mode::kExclusive ? LOCK_EX : LOCK_SH) == 0;
    const std::string who = "satstereo run, pid " + std::to_string(::getpid()) + " on test\n";
    if (held && ::ftruncate(fd, 0) == 0) (void)!::pwrite(fd, who.data(), who.size(), 0);
    const char c = held ? 'y' : 'n';
    (void)!::write(ready[1], &c, 1);
    char ignored;
    (void)!::read(release[0], &ignored, 1);  // returns when the parent closes its end
    ::_exit(0);
  }
  ::close(ready[1]);
  ::close(release[0]);
  char c = 0;
  EXPECT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_EQ(c, 'y');
  ::close(ready[0]);
  *child = pid;
  return release[1];
}

void Release(int pipe, pid_t child) {
  ::close(pipe);
  int status = 0;
  ::waitpid(child, &status, 0);
}

TEST(RunFolderLock, AnotherProcessHoldingItExclusivelyKeepsEveryoneOutAndIsNamed) {
  test::TempDir dir;
  pid_t child = 0;
  const int pipe = HoldInChild(dir.path(), Mode::kExclusive, &child);
  for (const Mode mode : {Mode::kShared, Mode::kExclusive}) {
    try {
      RunFolderLock lock(dir.path(), mode, "dsm");
      ADD_FAILURE() << "granted while another process holds the folder";
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::kInvalidInput);
      const std::string what = e.what();
      EXPECT_NE(what.find("in use"), std::string::npos) << what;
      EXPECT_NE(what.find("pid " + std::to_string(child)), std::string::npos) << what;
    }
  }
  Release(pipe, child);
  // Released by its holder's death or exit: granted now.
  EXPECT_NO_THROW(RunFolderLock(dir.path(), Mode::kExclusive, "dsm"));
}

TEST(RunFolderLock, WorkersShareItAndKeepAnExclusiveHolderOut) {
  test::TempDir dir;
  pid_t child = 0;
  const int pipe = HoldInChild(dir.path(), Mode::kShared, &child);
  EXPECT_NO_THROW(RunFolderLock(dir.path(), Mode::kShared, "fuse"));
  EXPECT_THROW(RunFolderLock(dir.path(), Mode::kExclusive, "finish"), Error);
  Release(pipe, child);
  EXPECT_NO_THROW(RunFolderLock(dir.path(), Mode::kExclusive, "finish"));
}

TEST(RunFolderLock, IsReentrantWithinAProcess) {
  test::TempDir dir;
  {
    const RunFolderLock outer(dir.path(), Mode::kExclusive, "dsm");
    // The stages the composition calls take it again: granted.
    EXPECT_NO_THROW(RunFolderLock(dir.path(), Mode::kShared, "run"));
    EXPECT_NO_THROW(RunFolderLock(dir.path(), Mode::kExclusive, "finish"));
    // Still held against others.
    pid_t child = 0;
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    child = ::fork();
    if (child == 0) {
      const int fd = ::open(RunFolderLock::LockPath(dir.path()).c_str(), O_RDWR);
      const char c = (fd >= 0 && ::flock(fd, LOCK_SH | LOCK_NB) != 0) ? 'y' : 'n';
      (void)!::write(ready[1], &c, 1);
      ::_exit(0);
    }
    char c = 0;
    EXPECT_EQ(::read(ready[0], &c, 1), 1);
    EXPECT_EQ(c, 'y') << "another process took a shared lock under this one's exclusive hold";
    ::waitpid(child, nullptr, 0);
    ::close(ready[0]);
    ::close(ready[1]);
  }
  {
    const RunFolderLock shared(dir.path(), Mode::kShared, "run");
    EXPECT_NO_THROW(RunFolderLock(dir.path(), Mode::kShared, "fuse"));
    EXPECT_THROW(RunFolderLock(dir.path(), Mode::kExclusive, "finish"), Error);  // no upgrade
  }
  EXPECT_THROW(RunFolderLock(dir.File("missing/folder"), Mode::kShared, "run"), Error);
}

}  // namespace
}  // namespace satstereo
