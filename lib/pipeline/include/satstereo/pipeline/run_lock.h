#pragma once

// One run per folder. A run folder carries a lock file (DIR/.satstereo.lock, flock: released by the
// kernel when its holder dies, on NFSv4 too). The steps that own the folder (dsm, plan, finish) hold
// it exclusively; the workers of one run (run, fuse) share it, so that any number of them work side
// by side while no second run, plan or finish can start. The one who cannot take it gets an error
// naming who holds it.

#include <memory>
#include <string>

namespace satstereo {

class RunFolderLock {
 public:
  enum class Mode { kShared, kExclusive };
  // Takes the lock of `run_dir` (which must exist) without waiting. Re-entrant within a process:
  // under an exclusive hold of this process any further lock of the folder is granted, under a
  // shared one a shared one. Throws Error(kInvalidInput) naming the holder when another process
  // holds it in a conflicting mode, Error(kIo) when the lock file cannot be created.
  RunFolderLock(const std::string& run_dir, Mode mode, const std::string& what);
  ~RunFolderLock();
  RunFolderLock(RunFolderLock&&) = default;
  RunFolderLock& operator=(RunFolderLock&&) = delete;
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

  static std::string LockPath(const std::string& run_dir);

  struct Hold;  // the process's one open lock file of a folder (run_lock.cc)

 private:
  std::shared_ptr<Hold> hold_;
};

}  // namespace satstereo
