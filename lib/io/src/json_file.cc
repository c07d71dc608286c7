#include "satstereo/io/json_file.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "satstereo/core/abbreviated.h"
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
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(ErrorCategory::kIo, path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCategory::kIo, path + ": " + unreadable);
  std::string text;
  try {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure& e) {
    throw Error(ErrorCategory::kIo, path + ": cannot read: " + e.what());
  }
  if (in.bad()) throw Error(ErrorCategory::kIo, path + ": cannot read");
  return ParseJsonText(text, path);
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& source) {
  // A key given twice in one object is ambiguous (nlohmann would keep the last): refused. The keys of
  // the objects being read, innermost last.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys.emplace_back();
    } else if (event == Event::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == Event::key && !keys.empty()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(key).second && duplicate.empty()) duplicate = key;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorCategory::kIo, source + ": truncated or not JSON: " + e.what());
  }
  if (!duplicate.empty()) {
    throw Error(ErrorCategory::kInvalidInput, source + ": the key \"" + Abbreviated(duplicate) + "\" is given twice");
  }
  return j;
}

}  // namespace satstereo
