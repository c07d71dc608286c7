#pragma once

// The fuzz input as a file, for the readers that take a path (GDAL opens files, the point cloud
// reader streams one): one file per process, rewritten for every input, removed at exit.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace satstereo::fuzz {

class InputFile {
 public:
  explicit InputFile(const std::string& suffix)
      : path_((std::filesystem::temp_directory_path() / ("satstereo_fuzz_" + std::to_string(::getpid()) + suffix))
                  .string()) {}
  ~InputFile() { std::remove(path_.c_str()); }
  const std::string& Write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f != nullptr) {
      if (size > 0) std::fwrite(data, 1, size, f);
      std::fclose(f);
    }
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace satstereo::fuzz
