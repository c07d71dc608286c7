#pragma once

// The protocol that makes a job or a fusion tile idempotent in a shared run folder: a lock file held
// while it runs (flock: released by the kernel when the process dies, on NFS too), its output built
// under a temporary name and renamed into place when complete. Under the lock, the temporaries of
// earlier holders that died are stale and removed.

#include <optional>
#include <string>
#include <vector>

#include "satstereo/core/non_copyable.h"

namespace satstereo::internal {

class WorkItemLock : NonCopyable {
 public:
  // Takes the lock at `path` (creating its folder) without waiting; held() false when another
  // process holds it. Throws Error(kIo) when the lock file cannot be created.
  explicit WorkItemLock(const std::string& path);
  ~WorkItemLock();
  bool held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

// This machine's name ("host" when the system gives none).
std::string HostName();

// ".tmp-NAME-HOST-PID": the temporary name of `name` in this process.
std::string TemporaryName(const std::string& name);
// The holder of the temporary file `file` of `name` (TemporaryName's): nullopt when it is not one.
struct TemporaryHolder {
  std::string host;
  int pid = 0;  // 0 when the name holds none
};
std::optional<TemporaryHolder> HolderOfTemporary(const std::string& file, const std::string& name);
// Removes every temporary of `name` (any host, any process) in `folder`; returns their holders
// ("HOST-PID"), the attempts that died before they ended.
std::vector<std::string> RemoveTemporaries(const std::string& folder, const std::string& name);

// Removes the temporaries AtomicOutput left for files named `stem`.EXT in `folder` (".STEM.tmp-...").
void RemoveAtomicTemporaries(const std::string& folder, const std::string& stem);

}  // namespace satstereo::internal
