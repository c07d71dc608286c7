#include "bench_support.h"

#include <cstdlib>
#include <filesystem>

namespace satstereo::bench {

std::string DataPath(const std::string& relative) {
  const char* env = std::getenv("SATSTEREO_DATA_DIR");
  const std::string dir = env != nullptr && *env != '\0' ? env : SATSTEREO_DEFAULT_DATA_DIR;
  const std::string path = dir + "/" + relative;
  return std::filesystem::exists(path) ? path : std::string();
}

}  // namespace satstereo::bench
