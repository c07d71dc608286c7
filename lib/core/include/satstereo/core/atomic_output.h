#pragma once

#include <string>

#include "satstereo/core/non_copyable.h"

namespace satstereo {

// An output file that appears under its final name only when complete. Writers write to temp_path()
// (same directory, so the rename is atomic, same extension, so format drivers recognize it) and call
// Commit(); if Commit() is never reached (an exception, a crash), the destructor removes the temporary
// file and the final name is untouched. An existing file at the final name is replaced on Commit();
// when the final name is a symlink, its target is (the link stays a link).
class AtomicOutput : NonCopyable {
 public:
  // Throws Error(kIo) naming the path when its directory does not exist or is not a directory.
  explicit AtomicOutput(const std::string& final_path);
  ~AtomicOutput();

  const std::string& final_path() const { return final_path_; }
  const std::string& temp_path() const { return temp_path_; }

  // Renames the temporary file to the final name. Throws Error(kIo) when the temporary file is
  // missing or the rename fails.
  void Commit();

 private:
  std::string final_path_;
  std::string write_path_;  // final_path_ with its symlinks followed
  std::string temp_path_;
  bool committed_ = false;
};

}  // namespace satstereo
