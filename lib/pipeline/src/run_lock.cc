#include "satstereo/pipeline/run_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "satstereo/core/error.h"
#include "work_item.h"

namespace satstereo {

namespace {

namespace fs = std::filesystem;

// What the lock file says of its holder(s): the last line each holder wrote.
std::string HolderOf(int fd) {
  // The holder writes its line just after it takes the lock: a file still empty is read again for a
  // moment, so that the message names the holder rather than "another process".
  for (int attempt = 0;; ++attempt) {
    char text[512] = {};
    const ssize_t n = ::pread(fd, text, sizeof(text) - 1, 0);
    std::string s = n > 0 ? std::string(text, static_cast<std::size_t>(n)) : std::string();
    while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
    if (!s.empty()) return s;
    if (attempt == 40) return "another process";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

// One per folder and process: flock locks belong to an open file, so the process opens it once.
// The folder itself is locked too: a lock file can be deleted under a worker (and the next process
// would lock a new one), the folder cannot while it holds the run. Where the file system cannot
// flock a folder (NFS emulates flock with byte-range locks, which a folder's read-only descriptor
// cannot take exclusively), the file's lock stands alone.
struct RunFolderLock::Hold {
  std::string path;
  int fd = -1;
  int folder_fd = -1;
  Mode mode = Mode::kShared;
  ~Hold() {
    if (fd >= 0) ::close(fd);  // releases the locks
    if (folder_fd >= 0) ::close(folder_fd);
  }
};

namespace {

std::mutex& RegistryMutex() {
  static std::mutex m;
  return m;
}

std::map<std::string, std::weak_ptr<RunFolderLock::Hold>>& Registry() {
  static std::map<std::string, std::weak_ptr<RunFolderLock::Hold>> holds;
  return holds;
}

}  // namespace

std::string RunFolderLock::LockPath(const std::string& run_dir) {
  return (fs::path(run_dir) / ".satstereo.lock").string();
}

RunFolderLock::RunFolderLock(const std::string& run_dir, Mode mode, const std::string& what) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(fs::absolute(run_dir, ec), ec);
  const std::string key = canonical.string();
  const std::string path = LockPath(run_dir);
  std::lock_guard<std::mutex> guard(RegistryMutex());
  if (std::shared_ptr<Hold> held = Registry()[key].lock()) {
    if (held->mode == Mode::kExclusive || mode == Mode::kShared) {
      hold_ = held;
      return;
    }
    throw Error(ErrorCategory::kInvalidInput,
                run_dir + ": " + what + " needs the run folder alone, and this process works in it already");
  }
  auto hold = std::make_shared<Hold>();
  hold->path = path;
  hold->mode = mode;
  hold->fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (hold->fd < 0) {
    throw Error(ErrorCategory::kIo, path + ": cannot create the run folder's lock file: " + std::strerror(errno));
  }
  const int operation = (mode == Mode::kExclusive ? LOCK_EX : LOCK_SH) | LOCK_NB;
  hold->folder_fd = ::open(run_dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  bool folder_busy = false;
  if (hold->folder_fd >= 0 && ::flock(hold->folder_fd, operation) != 0) {
    folder_busy = errno == EWOULDBLOCK;
    ::close(hold->folder_fd);  // busy, or no flock on folders here
    hold->folder_fd = -1;
  }
  if (folder_busy || ::flock(hold->fd, operation) != 0) {
    const std::string holder = HolderOf(hold->fd);
    throw Error(ErrorCategory::kInvalidInput,
                run_dir + ": the run folder is in use (" + holder + "); " + what +
                    " cannot start until it ends. Workers of one run share a folder (run, fuse); a dsm, plan or "
                    "finish needs it alone");
  }
  // Who holds it, for the next one who cannot take it.
  const std::string line =
      "satstereo " + what + ", pid " + std::to_string(::getpid()) + " on " + internal::HostName() + "\n";
  // Written over the last holder's line, then cut to its length: the file is never empty between.
  if (::pwrite(hold->fd, line.data(), line.size(), 0) == static_cast<ssize_t>(line.size())) {
    (void)!::ftruncate(hold->fd, static_cast<off_t>(line.size()));
  }
  Registry()[key] = hold;
  hold_ = std::move(hold);
}

RunFolderLock::~RunFolderLock() {
  if (!hold_) return;  // moved from
  std::lock_guard<std::mutex> guard(RegistryMutex());
  hold_.reset();
}

}  // namespace satstereo
