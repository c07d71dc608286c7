#include "work_item.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "satstereo/core/error.h"

namespace satstereo::internal {

namespace fs = std::filesystem;

WorkItemLock::WorkItemLock(const std::string& path) {
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(ErrorCategory::kIo, path + ": cannot create the lock file: " + std::strerror(errno));
  held_ = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
}

WorkItemLock::~WorkItemLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

std::string HostName() {
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) != 0) std::strcpy(host, "host");
  return host;
}

std::string TemporaryName(const std::string& name) {
  return ".tmp-" + name + "-" + HostName() + "-" + std::to_string(::getpid());
}

std::optional<TemporaryHolder> HolderOfTemporary(const std::string& file, const std::string& name) {
  const std::string prefix = ".tmp-" + name + "-";
  if (file.rfind(prefix, 0) != 0) return std::nullopt;
  const std::string rest = file.substr(prefix.size());  // HOST-PID; a host may hold '-'
  const std::size_t dash = rest.rfind('-');
  TemporaryHolder holder;
  holder.host = dash == std::string::npos ? rest : rest.substr(0, dash);
  if (dash != std::string::npos) holder.pid = std::atoi(rest.c_str() + dash + 1);
  return holder;
}

std::vector<std::string> RemoveTemporaries(const std::string& folder, const std::string& name) {
  const std::string prefix = ".tmp-" + name + "-";
  std::vector<std::string> holders;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.rfind(prefix, 0) != 0) continue;
    holders.push_back(file.substr(prefix.size()));
    std::error_code remove_ec;
    fs::remove_all(it->path(), remove_ec);
  }
  std::sort(holders.begin(), holders.end());
  return holders;
}

void RemoveAtomicTemporaries(const std::string& folder, const std::string& stem) {
  const std::string prefix = "." + stem + ".tmp-";
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().rfind(prefix, 0) == 0) fs::remove(it->path(), ec);
  }
}

}  // namespace satstereo::internal
