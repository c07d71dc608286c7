#include "satstereo/pipeline/job_json.h"

#include "satstereo/io/options_json.h"

namespace satstereo {

nlohmann::json JobStatusToJson(const JobStatus& s) { return RecordToJson(s); }

JobStatusFile JobStatusFileFromJson(const nlohmann::json& json, const std::string& source) {
  JobStatusFile file;
  ReadRecordJson(json, &file, "", source);
  return file;
}

}  // namespace satstereo
