#pragma once

// A job's status as status.json and report.json's tiles hold it.

#include <nlohmann/json.hpp>

#include "satstereo/pipeline/job.h"

namespace satstereo {

nlohmann::json JobStatusToJson(const JobStatus& status);
nlohmann::json JobDetailsToJson(const JobDetails& details);
// Throws nlohmann::json::exception for a missing or mistyped key.
JobDetails JobDetailsFromJson(const nlohmann::json& json);

}  // namespace satstereo
