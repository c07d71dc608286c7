#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace satstereo {

// Writes `json` (2-space indented, a final newline) to `path` atomically: the file appears under its
// name only when complete. Throws Error(kIo) naming the file.
void WriteJsonFile(const std::string& path, const nlohmann::json& json);

// The JSON document in `path`. Throws Error(kIo) "path: <unreadable>" when the file cannot be opened
// and Error(kInvalidInput) "path: not JSON: ..." when it does not parse.
nlohmann::json ReadJsonFile(const std::string& path, const std::string& unreadable = "cannot open");

}  // namespace satstereo
