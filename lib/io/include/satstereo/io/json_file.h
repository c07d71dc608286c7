#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace satstereo {

// Writes `json` (2-space indented, a final newline) to `path` atomically: the file appears under its
// name only when complete. Throws Error(kIo) naming the file.
void WriteJsonFile(const std::string& path, const nlohmann::json& json);

// The JSON document in `path`. Throws Error(kIo) "path: <unreadable>" when the file cannot be opened
// or read (a folder, for one) and "path: truncated or not JSON: ..." when it does not parse (a corrupt
// file, as the exit codes have it); Error(kInvalidInput) when an object gives a key twice.
nlohmann::json ReadJsonFile(const std::string& path, const std::string& unreadable = "cannot open");

// The same for a document already read; `source` names it in errors.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);

}  // namespace satstereo
