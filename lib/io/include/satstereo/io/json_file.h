#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace satstereo {

// Writes `json` (2-space indented, a final newline) to `path` atomically: the file appears under its
// name only when complete. Throws Error(kIo) naming the file.
void WriteJsonFile(const std::string& path, const nlohmann::json& json);

}  // namespace satstereo
