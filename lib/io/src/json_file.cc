#include "satstereo/io/json_file.h"

#include <fstream>

#include "satstereo/core/atomic_output.h"
#include "satstereo/core/error.h"

namespace satstereo {

void WriteJsonFile(const std::string& path, const nlohmann::json& json) {
  AtomicOutput output(path);
  {
    std::ofstream out(output.temp_path());
    out << json.dump(2) << "\n";
    out.flush();
    if (!out) throw Error(ErrorCategory::kIo, path + ": cannot write (disk full?)");
  }
  output.Commit();
}

nlohmann::json ReadJsonFile(const std::string& path, const std::string& unreadable) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCategory::kIo, path + ": " + unreadable);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kInvalidInput, path + ": not JSON: " + e.what());
  }
}

}  // namespace satstereo
