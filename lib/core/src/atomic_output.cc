#include "satstereo/core/atomic_output.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <system_error>

#include "satstereo/core/error.h"

namespace satstereo {

namespace fs = std::filesystem;

namespace {

// The file a path names: a symlink is followed (to a bounded depth), so that the output replaces
// the link's target and the link stays.
fs::path Followed(fs::path path) {
  std::error_code ec;
  for (int depth = 0; depth < 40 && fs::is_symlink(path, ec); ++depth) {
    const fs::path target = fs::read_symlink(path, ec);
    if (ec) break;
    path = target.is_absolute() ? target : path.parent_path() / target;
  }
  return path;
}

}  // namespace

AtomicOutput::AtomicOutput(const std::string& final_path) : final_path_(final_path) {
  const fs::path path = Followed(final_path);
  write_path_ = path.string();
  if (path.filename().empty()) {
    throw Error(ErrorCategory::kIo, final_path + ": not a file name");
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(ErrorCategory::kIo, final_path + ": cannot write, directory '" + dir.string() + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw Error(ErrorCategory::kIo, final_path + ": cannot write, directory '" + dir.string() + "' is not writable");
  }
  // Unique per process and per object: two threads writing two outputs never share a temporary.
  static std::atomic<unsigned> counter{0};
  const std::string tag = ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  std::string name = ".";
  name += path.stem().string();
  name += tag;
  name += path.extension().string();
  temp_path_ = (dir / name).string();
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

void AtomicOutput::Commit() {
  std::error_code ec;
  if (!fs::exists(temp_path_, ec)) {
    throw Error(ErrorCategory::kIo, final_path_ + ": the writer produced no file");
  }
  fs::rename(temp_path_, write_path_, ec);
  if (ec) {
    throw Error(ErrorCategory::kIo, final_path_ + ": cannot rename the completed file into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace satstereo
